#!/bin/bash
# tests/apps/bash_completion.sh FFMPC COMPLETION
# Drives the bash completion as bash does (COMP_WORDS, COMP_CWORD, then the function `complete`
# registered for ffmpc) and checks COMPREPLY: subcommands, options per subcommand, an option's
# choices, shipped config names and *.toml files for CONFIG, folders for DIR.
set -eu
ffmpc=$1
# shellcheck source=/dev/null
source "$2"
T=$(mktemp -d "${TMPDIR:-/tmp}/ffmpc-completion.XXXXXX")
trap 'rm -rf "$T"' EXIT
function=$(complete -p ffmpc | sed -n 's/.*-F \([^ ]*\) .*/\1/p')
[ -n "$function" ] || { echo "FAIL: no completion function registered for ffmpc"; exit 1; }

failed=0
# completes "WORDS..." EXPECTED...: the last word is the one being completed.
completes() {
  read -r -a COMP_WORDS <<<"$1"
  [[ $1 == *" " ]] && COMP_WORDS+=("")
  COMP_WORDS[0]=$ffmpc
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  COMPREPLY=()
  # As bash calls it: errexit is off in the function (an interactive shell's setting).
  "$function" ffmpc "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}" ||
    { echo "FAIL: '$1' returned $?"; failed=1; }
  shift
  local want got=" ${COMPREPLY[*]} "
  for want in "$@"; do
    if [[ $got != *" $want "* ]]; then
      echo "FAIL: '${COMP_WORDS[*]}' completes to [${COMPREPLY[*]}], not $want"; failed=1
    fi
  done
}
excludes() {
  completes "$1"
  local word
  for word in "${COMPREPLY[@]}"; do
    if [ "$word" = "$2" ]; then echo "FAIL: '$1' offers $2"; failed=1; fi
  done
}

completes "ffmpc " run study plot check inspect plugins plant controller config-reference
completes "ffmpc st" study
completes "ffmpc -" --help --version --verbose --quiet
completes "ffmpc run --" --set --out --progress --help
completes "ffmpc study --s" --set --shard
excludes "ffmpc run --" --shard
completes "ffmpc -v run --progress " auto bar lines none
completes "ffmpc check polishing_f" polishing_force_feedback
completes "ffmpc run polishing_force_feedback --set a=1 --out r polishing_t" polishing_torque_feedback
mkdir "$T/folder" && touch "$T/my.toml" "$T/notes.txt"
completes "ffmpc run $T/m" "$T/my.toml"
excludes "ffmpc run $T/n" "$T/notes.txt"
completes "ffmpc plot $T/f" "$T/folder"
completes "ffmpc inspect --urdf $T/n" "$T/notes.txt"
completes "ffmpc study --threads "
[ ${#COMPREPLY[@]} = 0 ] || { echo "FAIL: --threads completes to [${COMPREPLY[*]}]"; failed=1; }
[ "$failed" = 0 ] || exit 1
echo "bash completion: subcommands, options, choices, shipped configs, files and folders complete"
