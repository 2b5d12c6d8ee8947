#!/usr/bin/env bash
# The README's quick start runs as written: every ```bash block of its "Quick start" section, in
# order, each with `bash -e` in one scratch folder that looks like the repository's root after the
# build (build/, models/ and configs/ linked in). The ROS block runs against a roscore of its own on
# a free loopback port (ROS_MASTER_URI, and a `roscore` first on PATH that passes that port), so it
# never meets another run's master. Run as: bash readme.sh TRUSSSEG SRCDIR
set -u
T="$1"
S="$2"
. "$(dirname "$0")/lib/common.sh"

build="$(cd "$(dirname "$T")" && pwd)"
work="$dir/root"
mkdir -p "$work"
ln -s "$build" "$work/build"
ln -s "$S/models" "$work/models"
ln -s "$S/configs" "$work/configs"

# The blocks: fenced ```bash ... ``` between "## Quick start" and the next "## " heading.
/usr/bin/python3 - "$S/README.md" "$dir/blocks" <<'PY'
import os, re, sys
text = open(sys.argv[1]).read()
start = text.index("\n## Quick start")
end = text.find("\n## ", start + 1)
section = text[start:end if end >= 0 else len(text)]
blocks = re.findall(r"^```bash\n(.*?)^```$", section, flags=re.S | re.M)
assert len(blocks) >= 3, f"expected the CLI, Python and ROS blocks, found {len(blocks)}"
os.makedirs(sys.argv[2])
for i, b in enumerate(blocks):
    open(os.path.join(sys.argv[2], f"{i:02d}.sh"), "w").write(b)
PY
[ -d "$dir/blocks" ] || { echo "FAIL: no quick-start blocks in README.md"; exit 1; }

# Debian's interpreter first: the module is built for it (a fresh Debian's python3).
export PATH="/usr/bin:$PATH"
# A private ROS master: never the default port another run may be using.
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$dir/ros-home"
# roscore listens on 11311 whatever ROS_MASTER_URI says: the block's `roscore` gets the port here.
if command -v roscore >/dev/null; then
  mkdir -p "$dir/bin"
  printf '#!/bin/sh\nexec %s -p %s "$@"\n' "$(command -v roscore)" "$port" >"$dir/bin/roscore"
  chmod +x "$dir/bin/roscore"
  export PATH="$dir/bin:$PATH"
fi

for block in "$dir/blocks"/*.sh; do
  name="block $(basename "$block" .sh): $(head -1 "$block" | cut -c1-60)"
  if grep -q roscore "$block" && ! command -v roscore >/dev/null; then
    echo "FAIL $name: roscore not installed (scripts/install-deps.sh installs it)"
    fail=1
    continue
  fi
  # Its own process group, killed afterwards: a block that fails midway leaves no roscore behind.
  (cd "$work" && exec setsid timeout 150 bash -e "$block") >"$dir/out" 2>"$dir/err" &
  pid=$!
  wait $pid
  rc=$?
  kill -- -$pid 2>/dev/null
  if [ $rc -ne 0 ]; then
    echo "FAIL $name: exit $rc"
    sed 's/^/  | /' "$dir/err" "$dir/out" | tail -15
    fail=1
  fi
  case "$(basename "$block")" in
    00.sh)  # the CLI block's outputs
      for f in data/ortho/00000.pcd seg/ortho/00003.pcd ortho.json seg.png learned.pcd; do
        [ -s "$work/$f" ] || { echo "FAIL $name: no $f"; fail=1; }
      done ;;
    01.sh) grep -q "structure points" "$dir/out" || { echo "FAIL $name: no 'structure points' line"; fail=1; } ;;
    02.sh) tr "\r" "\n" <"$dir/out" | grep -qE "(^|[[:space:]])512$" || { echo "FAIL $name: no segmented cloud of width 512 came back:"; grep -v "^ *$" "$dir/out" | tail -8 | sed "s/^/  | /"; fail=1; } ;;
  esac
done

[ "$fail" -eq 0 ] && echo "readme: ok"
exit $fail
