#!/bin/sh
# The README's two commands:
#   ./dev.sh run   -> set up a virtual environment with the simulator and run the paper's scene 1
#   ./dev.sh test  -> set up a virtual environment with the dev extras and run the test suite
# Anything after the verb is passed on (to `wallfollow run` or to pytest).
set -eu
cd "$(dirname "$0")"

VENV=${WALLFOLLOW_VENV:-.venv}

pick_python() {
    for candidate in python3.11 python3.12 python3.13 python3.10 python3; do
        if command -v "$candidate" >/dev/null 2>&1 &&
            "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 10))' 2>/dev/null; then
            echo "$candidate"
            return 0
        fi
    done
    echo "dev.sh: need Python >= 3.10 on PATH" >&2
    exit 2
}

ensure_venv() {
    [ -x "$VENV/bin/python" ] && return 0
    py=$(pick_python)
    if ! "$py" -m venv "$VENV" 2>/dev/null; then
        # Debian and Ubuntu ship venv's pip bootstrap in a separate package.
        rm -rf "$VENV"
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
            ver=$("$py" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
            echo "dev.sh: installing python$ver-venv with apt-get" >&2
            apt-get update -qq && apt-get install -y -qq "python$ver-venv" >/dev/null
            "$py" -m venv "$VENV"
        else
            echo "dev.sh: '$py -m venv' failed; install your distribution's venv package (Debian: sudo apt-get install python3-venv)" >&2
            exit 2
        fi
    fi
    "$VENV/bin/python" -m pip install -q --upgrade pip
}

# Install the project with the given extras once, and again whenever pyproject.toml changes.
ensure_installed() {
    extras=$1
    stamp="$VENV/.installed-$extras"
    if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
        "$VENV/bin/python" -m pip install -q -e ".[$extras]"
        touch "$stamp"
    fi
}

verb=${1:-}
[ $# -gt 0 ] && shift
case "$verb" in
    run)
        ensure_venv
        ensure_installed sim
        exec "$VENV/bin/wallfollow" run "$@"
        ;;
    test)
        ensure_venv
        ensure_installed dev
        # The tests run on every core (pytest-xdist); tests that need the same exclusive
        # resource share an xdist_group and so one worker. A later -n or --dist wins, and
        # -p no:xdist (or -n 0) runs them in this process, one after another.
        parallel="-n auto --dist loadgroup"
        for arg in "$@"; do
            case "$arg" in no:xdist | -pno:xdist) parallel= ;; esac
        done
        rc=0
        # $parallel unquoted: two words, or none
        "$VENV/bin/python" -m pytest $parallel "$@" || rc=$?
        if [ "$rc" -eq 5 ]; then
            echo "dev.sh: pytest collected no tests; that is a failure here" >&2
            exit 1
        fi
        exit "$rc"
        ;;
    *)
        echo "usage: ./dev.sh run [wallfollow run options] | ./dev.sh test [pytest options]" >&2
        exit 2
        ;;
esac
