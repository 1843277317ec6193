#include "quadmc/io/fault.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <string>

namespace quadmc::io::fault {
namespace {

enum class Action { kill, sigint, sigterm, sigstop, meet };
enum class Event { point, sample, commit, start };
// Names in enum order.
constexpr const char* kActions[] = {"kill", "sigint", "sigterm", "sigstop", "meet"};
constexpr const char* kEvents[] = {"point", "sample", "commit", "start"};

struct Spec {
  bool armed = false;
  bool trace = false;
  Action action = Action::kill;
  Event event = Event::point;
  long count = 0;    // ARG as a number (0 when ARG is a text)
  std::string text;  // ARG as a text (point only)
  int rank = -1;     // -1: every rank
};

[[noreturn]] void refuse(const std::string& value, const std::string& why) {
  std::cerr << "quadmc: QUADMC_FAULT=\"" << value << "\": " << why
            << " (expected ACTION-at-EVENT:ARG[,rank=R]; ACTION kill, sigint, sigterm, sigstop or"
               " meet; EVENT point, sample, commit or start; docs/testing.md)\n";
  std::_Exit(2);
}

long number(const std::string& value, const std::string& text, const char* what, long least) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < least)
    refuse(value,
           std::string(what) + " \"" + text + "\" is not a number >= " + std::to_string(least));
  return n;
}

// The enum value named `name` in `names` (in enum order).
template <typename E, std::size_t N>
E named(const std::string& value, const std::string& name, const char* what,
        const char* const (&names)[N]) {
  for (std::size_t i = 0; i < N; ++i)
    if (name == names[i]) return static_cast<E>(i);
  refuse(value, std::string("unknown ") + what + " \"" + name + "\"");
}

Spec parse() {
  Spec s;
  s.trace = std::getenv("QUADMC_FAULT_TRACE") != nullptr;
  const char* env = std::getenv("QUADMC_FAULT");
  if (!env || !*env) return s;
  const std::string value = env;
  std::string rest = value;
  if (const auto comma = rest.rfind(",rank="); comma != std::string::npos) {
    s.rank = static_cast<int>(number(value, rest.substr(comma + 6), "rank", 0));
    rest.erase(comma);
  }
  const auto at = rest.find("-at-"), colon = rest.find(':');
  if (at == std::string::npos || colon == std::string::npos || colon < at)
    refuse(value, "no \"-at-\" and \":\"");
  const std::string action = rest.substr(0, at), event = rest.substr(at + 4, colon - at - 4),
                    arg = rest.substr(colon + 1);
  s.action = named<Action>(value, action, "action", kActions);
  s.event = named<Event>(value, event, "event", kEvents);
  if ((s.action == Action::meet) != (s.event == Event::start))
    refuse(value, "meet goes with start, and start with meet only");
  if (s.event == Event::point && !arg.empty() && (arg[0] < '0' || arg[0] > '9'))
    s.text = arg;
  else
    s.count = number(value, arg, "ARG", 1);
  s.armed = true;
  return s;
}

const Spec& spec() {
  static const Spec s = parse();
  return s;
}

std::atomic<int> g_rank{0};
std::atomic<bool> g_fired{false};

bool applies(Event e) {
  const Spec& s = spec();
  return s.armed && s.event == e && (s.rank < 0 || s.rank == g_rank.load()) && !g_fired.load();
}

void fire() {
  if (g_fired.exchange(true)) return;
  switch (spec().action) {
    case Action::kill:
      ::kill(::getpid(), SIGKILL);
      break;
    case Action::sigint:
      ::raise(SIGINT);
      break;
    case Action::sigterm:
      ::raise(SIGTERM);
      break;
    case Action::sigstop:
      ::raise(SIGSTOP);
      break;
    case Action::meet:
      break;
  }
}

// The meet action's state: tasks flying now, and whether ARG of them were ever flying at once.
std::mutex g_meet_mutex;
std::condition_variable g_meet;
long g_flying = 0;
bool g_met = false;

}  // namespace

void point(const char* where) {
  static std::atomic<long> count{0};
  const long n = ++count;
  if (spec().trace) std::cerr << "fault point " << n << ": " << where << "\n";
  if (applies(Event::point) &&
      (spec().text.empty() ? spec().count == n
                           : std::strstr(where, spec().text.c_str()) != nullptr))
    fire();
}

void committed(std::size_t n) {
  static std::atomic<long> total{0};
  const long now = total += static_cast<long>(n);
  if (spec().trace) std::cerr << "fault commit " << now << "\n";
  if (applies(Event::commit) && now >= spec().count) fire();
}

void sample_finished() {
  static std::atomic<long> count{0};
  const long n = ++count;
  if (applies(Event::sample) && n >= spec().count) fire();
}

void set_rank(int rank) {
  g_rank = rank;
}

Task::Task() {
  if (!applies(Event::start)) return;
  std::unique_lock lock(g_meet_mutex);
  if (++g_flying >= spec().count && !g_met) {
    g_met = true;
    std::cerr << "fault: " << spec().count << " tasks met\n";
    g_meet.notify_all();
  }
  if (!g_meet.wait_for(lock, std::chrono::seconds(60), [] { return g_met; })) {
    std::cerr << "fault: only " << g_flying << " of " << spec().count << " tasks met within 60 s\n";
    g_met = true;  // given up: the others do not wait again
    g_meet.notify_all();
  }
}

Task::~Task() {
  if (!applies(Event::start)) return;
  std::lock_guard lock(g_meet_mutex);
  --g_flying;
}

}  // namespace quadmc::io::fault
