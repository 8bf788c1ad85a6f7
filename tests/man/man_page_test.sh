#!/usr/bin/env bash
# Keeps the man page honest about the command line.
#
#   man_page_test.sh PEABODY MAN_PAGE
#
# Lists the subcommands `PEABODY --help` shows (and the subcommands of those
# that have their own, such as `golden record` and `golden check`), reads
# every flag `PEABODY SUB --help` shows, and fails naming each one the man
# page does not describe:
#
#  - every subcommand needs a subsection `.SS "peabody SUB"` and a usage line
#    in SYNOPSIS;
#  - every flag of a subcommand, long and short, must be named in the tag of
#    a `.TP` item of that subsection (flags are written `\-\-name` in roff;
#    the page is normalised before comparing); -h/--help and the program's
#    own flags (--version) belong in the OPTIONS section;
#  - a flag whose help shows a default (`--spp INT:POSITIVE=16`) must give
#    that default in its item's text;
#  - and the other way round, the page may not describe a flag, or have a
#    subsection for a subcommand, that the help does not show.
#
# Then `groff -man -Tutf8 -ww -z` must print no warning. Without groff that
# part is skipped: exit 77 ("SKIPPED: groff not installed") when everything
# else passed.
set -uo pipefail
export LC_ALL=C

peabody=${1:?usage: man_page_test.sh PEABODY MAN_PAGE}
page=${2:?usage: man_page_test.sh PEABODY MAN_PAGE}
[[ -x $peabody ]] || { echo "FAIL: '$peabody' is not an executable"; exit 1; }
[[ -r $page ]] || { echo "FAIL: cannot read the man page '$page'"; exit 1; }
page_name=$(basename "$page")

failures=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

# ---------------------------------------------------------------------------
# The man page as records, one a line, fields separated by US (\037):
#   H <section>                  a .SH or .SS heading
#   I <section> <flags> <text>   a .TP item: the flags its tag names, its text
#   T <section> <text>           a line of text (request names removed)
# Font and zero-width escapes are dropped, \- becomes -, other special
# characters become what they print or a blank, and comments are removed.
plain_page() {
    sed -E \
        -e 's/\\".*$//' \
        -e 's/\\f\[[^]]*\]//g' -e 's/\\f\(..//g' -e 's/\\f.//g' \
        -e 's/\\[&%:|^,/)]//g' \
        -e 's/\\-/-/g' \
        -e 's/\\\(dq/"/g' -e "s/\\\\\\(aq/'/g" -e 's/\\\(ti/~/g' \
        -e 's/\\\(..|\\\[[^]]*\]/ /g' \
        -e 's/\\~/ /g' -e 's/\\e/\\/g' \
        "$page"
}

page_records() {
    plain_page | awk -v US=$'\037' '
        function flags_in(t,    n, i, parts, out) {
            gsub(/[^A-Za-z0-9-]/, " ", t)
            n = split(t, parts, " ")
            out = ""
            for (i = 1; i <= n; i++)
                if (parts[i] ~ /^--?[A-Za-z0-9]/) out = out " " parts[i]
            return substr(out, 2)
        }
        function text_of(line) {
            if (line ~ /^[.\047]/) sub(/^[.\047][ \t]*[A-Za-z]*[ \t]*/, "", line)
            gsub(/"/, "", line)
            gsub(/\t/, " ", line)
            return line
        }
        function flush() {
            if (have) print "I" US sec US flags_in(tag) US body
            have = 0; tag = ""; body = ""
        }
        {
            line = $0
            if (line ~ /^\.(SH|SS)([ \t]|$)/) {
                flush()
                sec = text_of(line)
                sub(/^ +/, "", sec); sub(/ +$/, "", sec)
                print "H" US sec
                next
            }
            if (line ~ /^\.(TP|TQ)([ \t]|$)/) {
                if (line ~ /^\.TP/) flush()
                have = 1; intag = 1
                next
            }
            if (line ~ /^\.(PP|P|LP|IP)([ \t]|$)/) { flush(); next }
            if (line ~ /^\.SY([ \t]|$)/) flush()
            if (line ~ /^\.[ \t]*$/) next
            t = text_of(line)
            if (intag) { tag = tag " " t; intag = 0 }
            else if (have) body = body " " t
            print "T" US sec US t
        }
        END { flush() }'
}

records=$(page_records)

declare -A has_section=()     # section name -> 1
declare -A tagged=()          # "section|flag" -> 1
declare -A item_text=()       # "section|flag" -> the text of its item
declare -A page_flags=()      # "section" -> the flags its items name
synopsis=""
while IFS=$'\037' read -r kind sec a b; do
    case $kind in
        H) has_section[$sec]=1 ;;
        I)
            for f in $a; do
                tagged["$sec|$f"]=1
                item_text["$sec|$f"]+=" $b"
                page_flags[$sec]+=" $f"
            done
            ;;
        T) [[ $sec == SYNOPSIS ]] && synopsis+=" $a " ;;
    esac
done <<<"$records"

# ---------------------------------------------------------------------------
# The command line, from the help texts.

# `peabody ... --help`; its status is the command's. (It runs in a command
# substitution, so the caller reports a failure.)
help_of() {
    "$peabody" "$@" --help 2>&1
}

# The names under "Subcommands:".
subcommands_in() {
    awk '/^Subcommands:/ { on = 1; next }
         on && /^[^ ]/   { on = 0 }
         on && /^  [a-z]/ { print $1 }'
}

# One line per flag name: "FLAG<TAB>DEFAULT" (DEFAULT empty when the help
# shows none). An option's line starts, indented (deeper inside an option
# group), with its names such as "-I,--include-dir", then its type and
# default ("INT:POSITIVE=16", "TEXT:{auto,bar,json,none}=auto"), then after
# two blanks, or on the next line, its description.
flags_in() {
    awk '{
        if (!match($0, /^ +-/) || RLENGTH > 12) next
        head = substr($0, RLENGTH)
        cut = index(head, "  ")
        if (cut > 0) head = substr(head, 1, cut - 1)
        names = head; sub(/ .*/, "", names)
        spec = substr(head, length(names) + 1)
        dflt = ""
        if (match(spec, /(TEXT|INT|UINT|FLOAT|POSITIVE|NONNEGATIVE|[]}])=[^ ]+/)) {
            dflt = substr(spec, RSTART, RLENGTH); sub(/^[^=]*=/, "", dflt)
        }
        n = split(names, each, ",")
        for (i = 1; i <= n; i++) if (each[i] ~ /^-/) print each[i] "\t" dflt
    }'
}

# Whether TEXT holds WORD as a word of its own (a "." may follow it: the end
# of a sentence). The quoted part of a bash regex matches literally.
has_word() {
    [[ " $1 " =~ [^A-Za-z0-9.]"$2"[^A-Za-z0-9] ]]
}

top_help=$(help_of) || { fail "'peabody --help' failed:"$'\n'"$top_help"; exit 1; }
top_subs=$(subcommands_in <<<"$top_help")
[[ -n $top_subs ]] || { fail "found no subcommands in 'peabody --help':"$'\n'"$top_help"; exit 1; }

# The program's own flags (-h, --help, --version) are described in OPTIONS.
global_flags=0
while IFS=$'\t' read -r flag _; do
    [[ -n $flag ]] || continue
    global_flags=$((global_flags + 1))
    [[ -n ${tagged["OPTIONS|$flag"]:-} ]] ||
        fail "'peabody --help' shows $flag, which no .TP item of the OPTIONS section of $page_name describes"
done < <(flags_in <<<"$top_help")

# Every command: "check", ..., "golden record", "golden check", with its help.
# The helps are read in parallel: each start of peabody loads its libraries.
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
i=0
for sub in $top_subs; do
    (help_of "$sub" >"$scratch/$i.out"; echo $? >"$scratch/$i.rc") &
    i=$((i + 1))
done
wait
declare -a commands=()
declare -A help_text=()
declare -A known_command=()
i=0
for sub in $top_subs; do
    known_command[$sub]=1
    h=$(<"$scratch/$i.out")
    rc=$(<"$scratch/$i.rc")
    i=$((i + 1))
    ((rc == 0)) || { fail "'peabody $sub --help' failed:"$'\n'"$h"; continue; }
    kids=$(subcommands_in <<<"$h")
    help_text[$sub]=$h
    # A group (golden) is documented through its subcommands, unless it has
    # flags of its own besides --help.
    if [[ -n $kids ]]; then
        own=$(flags_in <<<"$h")
        if grep -qvE '^(-h|--help)'$'\t' <<<"$own"; then commands+=("$sub"); fi
        for kid in $kids; do
            known_command["$sub $kid"]=1
            kh=$(help_of "$sub" "$kid") || { fail "'peabody $sub $kid --help' failed:"$'\n'"$kh"; continue; }
            help_text["$sub $kid"]=$kh
            commands+=("$sub $kid")
        done
    else
        commands+=("$sub")
    fi
done

summary=()
total_flags=0
for cmd in "${commands[@]}"; do
    sec="peabody $cmd"
    if [[ -z ${has_section[$sec]:-} ]]; then
        fail "'peabody $cmd' has no subsection in $page_name (.SS \"peabody $cmd\")"
    fi
    if [[ $synopsis != *" peabody $cmd "* ]]; then
        fail "'peabody $cmd' has no usage line in the SYNOPSIS of $page_name"
    fi
    declare -A shown=()
    count=0
    while IFS=$'\t' read -r flag dflt; do
        [[ -n $flag ]] || continue
        [[ $flag == -h || $flag == --help ]] && continue   # in OPTIONS, checked above
        shown[$flag]=1
        count=$((count + 1))
        if [[ -z ${tagged["$sec|$flag"]:-} ]]; then
            fail "'peabody $cmd --help' shows $flag, which $page_name does not describe under \"peabody $cmd\" (no .TP item names it)"
            continue
        fi
        if [[ -n $dflt ]] && ! has_word "${item_text["$sec|$flag"]}" "$dflt"; then
            fail "'peabody $cmd --help' shows the default $dflt for $flag, which its item under \"peabody $cmd\" in $page_name does not give"
        fi
    done < <(flags_in <<<"${help_text[$cmd]}")
    for flag in ${page_flags[$sec]:-}; do
        [[ -n ${shown[$flag]:-} ]] ||
            fail "$page_name describes $flag under \"peabody $cmd\", but 'peabody $cmd --help' does not show it"
    done
    unset shown
    summary+=("$cmd: $count")
    total_flags=$((total_flags + count))
done

# No subsection for a command that does not exist (any more).
for sec in "${!has_section[@]}"; do
    [[ $sec == peabody\ * ]] || continue
    [[ -n ${known_command[${sec#peabody }]:-} ]] ||
        fail "$page_name has a subsection \"$sec\", but 'peabody --help' shows no such subcommand"
done

# ---------------------------------------------------------------------------
# The page must format without a warning.
groff_missing=0
if command -v groff >/dev/null 2>&1; then
    warnings=$(groff -man -Tutf8 -ww -z "$page" 2>&1)
    [[ -z $warnings ]] || fail "groff -man -Tutf8 -ww -z $page_name warns:"$'\n'"$warnings"
else
    groff_missing=1
fi

if ((failures > 0)); then
    echo "$failures problem(s) in $page"
    exit 1
fi
echo "$page_name describes ${#commands[@]} subcommands with $total_flags flag names (${summary[*]/%/,} and $global_flags of peabody itself)"
if ((groff_missing)); then
    echo "SKIPPED: groff not installed"
    exit 77
fi
echo "PASS"
