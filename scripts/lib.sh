# Shared helpers for scripts/*: sourced, not run.
QUADMC_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
JOBS="${QUADMC_JOBS:-$(nproc)}"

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

# Configure and build one CMake preset.
quadmc_build() {
  local preset="$1"; shift
  cmake --preset "$preset" -S "$QUADMC_ROOT" "$@" >/dev/null
  cmake --build --preset "$preset" -j "$JOBS"
}
