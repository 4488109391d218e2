#!/bin/sh
# tests/apps/man_page.sh FFMPC MAN_PAGE
# The man page renders without a groff warning and documents every subcommand `ffmpc --help`
# lists, with every option `ffmpc <subcommand> --help` lists.
set -eu
ffmpc=$1
page=$2
command -v man >/dev/null || { echo "skipped: man is missing (scripts/bootstrap installs man-db)"; exit 77; }
T=$(mktemp -d "${TMPDIR:-/tmp}/ffmpc-man.XXXXXX")
trap 'rm -rf "$T"' EXIT

LC_ALL=C MANWIDTH=100 man --warnings -l "$page" >"$T/page.txt" 2>"$T/warnings.txt"
if [ -s "$T/warnings.txt" ]; then echo "FAIL: man reports:"; cat "$T/warnings.txt"; exit 1; fi
grep -q "^NAME" "$T/page.txt" || { echo "FAIL: no NAME section"; cat "$T/page.txt"; exit 1; }

# The subcommands: the lines of --help's "Subcommands:" section.
"$ffmpc" --help | awk '/^Subcommands:/ { on = 1; next } on && /^  [a-z]/ { print $1 } on && /^$/ { exit }' \
  >"$T/commands.txt"
[ -s "$T/commands.txt" ] || { echo "FAIL: ffmpc --help lists no subcommand"; exit 1; }
missing=0
while read -r command; do
  if ! grep -q "^   ffmpc $command\$" "$T/page.txt"; then
    echo "FAIL: no section for 'ffmpc $command'"; missing=1
  fi
  for option in $("$ffmpc" "$command" --help | grep -oE '^  (-[a-zA-Z],)?--[a-z][a-z-]*' |
                  sed 's/.*--/--/'); do
    # The page prints the section's options under its heading: look between it and the next.
    if ! awk -v h="   ffmpc $command" -v o="$option" '
        $0 == h { on = 1; next } on && /^   ffmpc [a-z-]*$/ { exit } on && index($0, o) { found = 1 }
        END { exit !found }' "$T/page.txt"; then
      echo "FAIL: 'ffmpc $command' has no $option in the man page"; missing=1
    fi
  done
done <"$T/commands.txt"
[ "$missing" = 0 ] || exit 1
echo "man page: renders cleanly; $(wc -l <"$T/commands.txt") subcommands and their options documented"
