#!/bin/sh
# Check the Debian packages cavsim needs (.ci/packages.txt); with --install
# (as root) install the missing ones first.  Prints exactly what is missing
# and exits 1 if anything still is.
set -u
here=$(dirname "$0")
missing=""
for pkg in $(cat "$here/packages.txt"); do
    status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null)
    case "$status" in *"install ok installed"*) ;; *) missing="$missing $pkg" ;; esac
done
if [ -n "$missing" ] && [ "${1:-}" = "--install" ]; then
    if [ "$(id -u)" -ne 0 ]; then
        echo "cavsim: missing Debian packages:$missing" >&2
        echo "cavsim: run as root, or: sudo apt-get install$missing" >&2
        exit 1
    fi
    echo "cavsim: installing:$missing" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >&2 || exit 1
    exec "$0"
fi
if [ -n "$missing" ]; then
    echo "cavsim: missing Debian packages:$missing (make deps installs them as root)" >&2
    exit 1
fi
exit 0
