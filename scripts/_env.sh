# Shared by scripts/demo and scripts/test: make .venv if missing and install the package.
# Usage: [EXTRAS=dev] source scripts/_env.sh
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "creating .venv with $($PYTHON --version)"
  "$PYTHON" -m venv .venv
fi
# Offscreen rendering needs EGL (Mesa llvmpipe works on CPU); the image usually has it.
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1'; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing EGL for offscreen rendering (libegl1, libgl1-mesa-dri)"
    apt-get update -qq && apt-get install -y -qq libegl1 libgl1-mesa-dri >/dev/null
  else
    echo "warning: libEGL not found; video rendering will fail (apt-get install libegl1 libgl1-mesa-dri)" >&2
  fi
fi
extras="${EXTRAS:-}"
target="."
[ -n "$extras" ] && target=".[$extras]"
echo "installing halfcar-mj ($target) and its dependencies into .venv (a few minutes the first time)"
.venv/bin/python -m pip install --quiet --disable-pip-version-check --progress-bar on -e "$target"
export PATH="$ROOT/.venv/bin:$PATH"
