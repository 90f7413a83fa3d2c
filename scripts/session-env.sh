# shellcheck shell=bash
# Sourced (not run) by scripts/test, scripts/demo and scripts/test-window: what a program that
# opens a Vulkan device needs from the session when there is none (CI, ssh, a container).
#
# Mesa's Vulkan loader probes Wayland and prints "error: XDG_RUNTIME_DIR is invalid or not set"
# on every device creation when there is no usable runtime directory: give it an empty private
# one (mktemp -d makes it 0700, as the XDG spec asks).
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "$XDG_RUNTIME_DIR" ] || [ ! -O "$XDG_RUNTIME_DIR" ] \
  || [ ! -w "$XDG_RUNTIME_DIR" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d "${TMPDIR:-/tmp}/bevy_ocean-runtime.XXXXXX")"
  export XDG_RUNTIME_DIR
fi
