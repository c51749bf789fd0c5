#!/usr/bin/env bash
# Writes the man page or the bash completion of the cellsched program from its --help texts (build
# step of cmake/install.cmake). The command table is the program's own: `cellsched --help` lists
# the subcommands, each `cellsched SUB --help` gives that subcommand's usage and options.
#
#   cli_docs.sh man CELLSCHED OUT.1 HELP2MAN
#   cli_docs.sh completion CELLSCHED OUT
set -euo pipefail
mode="$1" cli="$2" out="$3"
mkdir -p "$(dirname "$out")"

# The first word of each line of the "Subcommands:" block of the top-level help.
mapfile -t subcommands < <("$cli" --help | awk '/^[A-Za-z ]*[Ss]ubcommands:/ {s = 1; next}
                                                 s && /^[^ ]/ {s = 0}
                                                 s && NF {print $1}')
((${#subcommands[@]})) || { echo "cli_docs.sh: no subcommands in '$cli --help'" >&2; exit 1; }

# The options of one subcommand: first fields of its help lines that start with an option name,
# split at commas ("-h,--help").
options_of() {
  "$cli" "$1" --help | awk '/^ +-[-A-Za-z]/ {n = split($1, a, ","); for (i = 1; i <= n; i++)
                                                if (a[i] ~ /^--?[A-Za-z]/) print a[i]}' | sort -u
}

case "$mode" in
  man)
    help2man="$4"
    include="$out.include"
    {
      echo "[COMMANDS]"
      for sub in "${subcommands[@]}"; do
        echo ".SS \"cellsched $sub\""
        echo ".nf"
        # Verbatim: backslashes escaped, each line guarded against being read as a request.
        "$cli" "$sub" --help | sed -e 's/\\/\\e/g' -e 's/^/\\\&/'
        echo ".fi"
      done
      cat <<'ROFF'
[FILES]
.TP
.I share/cellsched/configs/
example cells and presets (under the install prefix: /usr for the .deb, /usr/local by default)
.TP
.I share/cellsched/schema/cell.schema.json
JSON Schema of the cell config
.TP
.I share/doc/cellsched/
README.md and docs/model.md, the contract of configs, results and cycle times
[EXIT STATUS]
0 on success, 2 for bad input or arguments (message on stderr, nothing on stdout), 1 otherwise.
ROFF
    } >"$include"
    # C.UTF-8 (in libc-bin, always there) keeps the help texts' UTF-8 (…, §) instead of "?".
    "$help2man" --no-info --locale=C.UTF-8 --section=1 --name="time-optimal task scheduling for two robot arms" \
        --include="$include" --output="$out.tmp" "$cli"
    mv "$out.tmp" "$out"
    ;;
  completion)
    {
      echo "# bash completion for cellsched; generated from its --help texts by cmake/cli_docs.sh."
      echo "_cellsched() {"
      echo '  local cur="${COMP_WORDS[COMP_CWORD]}" opts'
      echo '  if ((COMP_CWORD == 1)); then'
      echo "    mapfile -t COMPREPLY < <(compgen -W \"${subcommands[*]} --help --version\" -- \"\$cur\")"
      echo '    return'
      echo '  fi'
      echo '  case "${COMP_WORDS[1]}" in'
      for sub in "${subcommands[@]}"; do
        echo "    $sub) opts=\"$(options_of "$sub" | tr '\n' ' ' | sed 's/ $//')\" ;;"
      done
      echo '    *) opts="" ;;'
      echo '  esac'
      echo '  if [[ "$cur" == -* ]]; then'
      echo '    mapfile -t COMPREPLY < <(compgen -W "$opts" -- "$cur")'
      echo '  else'
      echo '    compopt -o filenames 2>/dev/null'
      echo '    mapfile -t COMPREPLY < <(compgen -f -- "$cur")'
      echo '  fi'
      echo "}"
      echo "complete -F _cellsched cellsched"
    } >"$out.tmp"
    bash -n "$out.tmp"
    mv "$out.tmp" "$out"
    ;;
  *) echo "cli_docs.sh: unknown mode $mode (man | completion)" >&2; exit 2 ;;
esac
