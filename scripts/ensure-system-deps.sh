#!/bin/sh
# Installs the Debian libraries headless rendering needs (EGL + Mesa's llvmpipe),
# only when they are missing and only when we may (root with apt-get).
# Fast no-op when everything is present.
set -u
missing=""
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
have_lib 'libEGL.so.1' || missing="$missing libegl1"
have_lib 'libGL.so.1' || missing="$missing libgl1"
# llvmpipe itself: Mesa's EGL vendor and DRI drivers
ls /usr/share/glvnd/egl_vendor.d/*mesa* >/dev/null 2>&1 || missing="$missing libegl-mesa0"
ls /usr/lib/*/dri/swrast_dri.so /usr/lib/*/dri/kms_swrast_dri.so >/dev/null 2>&1 \
    || missing="$missing libgl1-mesa-dri"
# Hydrogen's kits and demo songs (interchange tests) and h2cli (the side-by-side test):
# tried once per machine; without them (offline, not root) those tests skip.
h2=""
[ -f /usr/share/hydrogen/data/drumkits/GMRockKit/drumkit.xml ] || h2="$h2 hydrogen-data"
command -v h2cli >/dev/null 2>&1 || h2="$h2 hydrogen"
# Debian's other Hydrogen kits (circAfrique v4, VariBreaks, ...: 14 more, 143 MB):
# every one must import and render.
[ -d "/usr/share/hydrogen/data/drumkits/circAfrique v4" ] || h2="$h2 hydrogen-drumkits"
# Xvfb: a virtual display for the native-window viewer's test (drumtutor view --window).
command -v Xvfb >/dev/null 2>&1 || h2="$h2 xvfb"
h2_stamp="${TMPDIR:-/tmp}/.drumtutor-hydrogen-tried"
if [ -n "$h2" ] && [ ! -e "$h2_stamp" ] && [ "$(id -u)" = "0" ] \
        && command -v apt-get >/dev/null 2>&1; then
    touch "$h2_stamp" 2>/dev/null
    echo "installing Debian packages:$h2 (Hydrogen kits and songs for the import tests, a virtual display)"
    export DEBIAN_FRONTEND=noninteractive
    { apt-get install -y -qq --no-install-recommends $h2 >/dev/null 2>&1 \
      || { apt-get update -qq >/dev/null 2>&1 \
           && apt-get install -y -qq --no-install-recommends $h2 >/dev/null 2>&1; }; } \
        || echo "note: could not install$h2 (offline?); the tests that need them will skip" >&2
fi
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing Debian packages:$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null && apt-get install -y -qq $missing >/dev/null \
        || echo "warning: could not install$missing; the 3D view will fall back to text" >&2
else
    echo "note: missing Debian packages:$missing (run as root: apt-get install$missing);" \
         "the 3D view falls back to a text schematic without them" >&2
fi
exit 0
