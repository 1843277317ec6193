#pragma once
// Child processes for the end-to-end tests: start a program (with extra environment entries, e.g.
// a QUADMC_FAULT of engine/include/quadmc/io/fault.hpp) with its stdout and stderr appended to a
// log file, wait for it to exit or to stop, and read a file whole.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace quadmc::test {

// Starts `program args...` with `env` ("NAME=VALUE") before this process's environment, in `cwd`
// (when given); returns its pid.
inline pid_t spawn(const std::string& program, const std::vector<std::string>& args,
                   const std::filesystem::path& log, const std::vector<std::string>& env = {},
                   const std::filesystem::path& cwd = {}) {
  std::vector<std::string> full{program};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envs(env);
  for (char** e = environ; *e; ++e) envs.emplace_back(*e);
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + program);
  return pid;
}

// Exit code, or 128 + signal number when killed.
inline int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// What a child that should stop itself (a sigstop fault) did: stopped (still alive), or exited
// with `code` (exit code, or 128 + signal) before it stopped.
struct Stop {
  bool stopped = false;
  int code = 0;
};
inline Stop wait_stopped(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, WUNTRACED);
  if (WIFSTOPPED(status)) return {true, 0};
  return {false, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)};
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// "QUADMC_FAULT=spec", the environment entry of one injected fault.
inline std::string fault(const std::string& spec) {
  return "QUADMC_FAULT=" + spec;
}

}  // namespace quadmc::test
