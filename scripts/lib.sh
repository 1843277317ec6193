# Shared helpers for scripts/*: sourced, not run.
QUADMC_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
JOBS="${QUADMC_JOBS:-$(nproc)}"

# Debian's ccache when it is installed (scripts/setup installs it): a cache left by an earlier
# build on this machine makes unchanged files near free; a fresh machine builds without one.
# QUADMC_CCACHE=0 turns it off. Paths are made relative to the checkout (CCACHE_BASEDIR), so
# another clone of the same sources hits the same cache; CCACHE_NOHASHDIR keeps the build
# directory out of the hash of objects with debug information (the asan and fuzz trees' -g1), which
# ccache would otherwise hash, so those too hit from another clone (their debug info then names
# the first clone's directory).
if [[ "${QUADMC_CCACHE:-1}" == "1" ]] && command -v ccache >/dev/null; then
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.ccache}" CCACHE_BASEDIR="${CCACHE_BASEDIR:-$QUADMC_ROOT}"
  export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
  QUADMC_LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
else
  QUADMC_LAUNCHER=(-UCMAKE_CXX_COMPILER_LAUNCHER -UCMAKE_C_COMPILER_LAUNCHER)
fi

# A Python interpreter that sees Debian's python3-* packages. `python3` on PATH may be another
# interpreter (pyenv); Debian's is /usr/bin/python3.
quadmc_python() {
  local candidate
  for candidate in "${QUADMC_PYTHON:-}" /usr/bin/python3 python3; do
    [[ -n "$candidate" ]] || continue
    if "$candidate" -c 'import numpy, scipy, h5py, matplotlib' >/dev/null 2>&1; then
      echo "$candidate"; return 0
    fi
  done
  echo "no Python interpreter with numpy, scipy, h5py and matplotlib found; run scripts/setup" \
       "(Debian packages python3-numpy python3-scipy python3-h5py python3-matplotlib)" >&2
  return 1
}

# Configure one CMake preset (extra arguments: cache settings), then build TARGETS of it (all
# when none): quadmc_build PRESET [-DNAME=VALUE...] [TARGET...]
quadmc_build() {
  local preset="$1"; shift
  local defs=() targets=()
  for a in "$@"; do
    if [[ "$a" == -D* || "$a" == -U* ]]; then defs+=("$a"); else targets+=(--target "$a"); fi
  done
  cmake --preset "$preset" -S "$QUADMC_ROOT" "${QUADMC_LAUNCHER[@]}" "${defs[@]}" >/dev/null &&
    cmake --build --preset "$preset" -j "$JOBS" "${targets[@]}"
}

# Step timing for the summaries: step NAME starts a step (and ends the one before),
# step_times prints every step's wall time and the total.
QUADMC_STEP_NAMES=(); QUADMC_STEP_SECONDS=(); QUADMC_STEP_START=$SECONDS
step() {
  step_done
  QUADMC_STEP_NAMES+=("$*"); QUADMC_STEP_START=$SECONDS
  echo; echo "=== $*"
}
step_done() {  # ends the current step (idempotent)
  if ((${#QUADMC_STEP_NAMES[@]} > ${#QUADMC_STEP_SECONDS[@]})); then
    QUADMC_STEP_SECONDS+=($((SECONDS - QUADMC_STEP_START)))
  fi
}
step_times() {
  step_done
  local i total=0
  echo "step times (wall clock, $(nproc) cores):"
  for i in "${!QUADMC_STEP_SECONDS[@]}"; do
    printf '  %-44s %4d:%02d\n' "${QUADMC_STEP_NAMES[$i]}" $((QUADMC_STEP_SECONDS[i] / 60)) \
      $((QUADMC_STEP_SECONDS[i] % 60))
    total=$((total + QUADMC_STEP_SECONDS[i]))
  done
  printf '  %-44s %4d:%02d\n' "total" $((total / 60)) $((total % 60))
}
