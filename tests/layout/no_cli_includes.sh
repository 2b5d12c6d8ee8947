#!/usr/bin/env bash
# The front ends translate their own options into a method::MethodSpec and reach nothing of the
# CLI's: no file outside apps/ includes a header of apps/ (by the names the CLI's include
# directories give them: "methods.hpp", "learn/plugin.hpp", ...). Run as: bash no_cli_includes.sh SRCDIR
set -u
src="$1"
fail=0
cd "$src" || exit 1
names=$(cd apps && find . -name '*.hpp' | sed 's|^\./[^/]*/||' | sort -u)
[ -n "$names" ] || { echo "FAIL: no headers found under apps/"; exit 1; }
for name in $names; do
  hits=$(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.h' "#include *[\"<]$name[\">]" \
         src include ros python tests bench fuzz examples 2>/dev/null)
  if [ -n "$hits" ]; then
    echo "FAIL: a CLI header ($name) included outside apps/:"
    echo "$hits" | sed 's/^/  | /'
    fail=1
  fi
done
exit $fail
