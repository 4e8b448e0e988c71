#!/usr/bin/env bash
# Makes the reference traces of the Mario AI Framework's game (a checkout of
# amidos2006/Mario-AI-Framework, given as its folder) that the Rust port of its engine is replayed
# against tick by tick: builds the framework's engine and A* agent with tools/marioai/MarioTrace.java,
# then for each level file (SAMPLES_DIR/*.txt and this repository's
# crates/platformer/tests/traces/levels/*.txt), each start mode (small, fire) and each player (the
# framework's A*, two seeded random scripts) records an inputs file, replays it into a trace CSV, and
# checks that the replay reproduces the recorded run's own trace byte for byte. Writes
# OUT_DIR/<level>.<small|fire>.<astar|random1|random2>.inputs and .csv, and prints a Markdown table
# of the traces on stdout (the one in crates/platformer/tests/traces/README.md). Needs a JDK
# (Debian: default-jdk-headless). The A* plays against a wall clock, so its inputs differ run to run.
#
#   [ONLY_MISSING=1] tools/marioai/traces.sh FRAMEWORK_DIR SAMPLES_DIR OUT_DIR > table.md
#
# e.g. tools/marioai/traces.sh ../ref/fw ../shared/data/marioai crates/platformer/tests/traces
# (SAMPLES_DIR holds the framework's sample levels, which the repository does not commit). The
# game runs 200 seconds; the A* plays at most 3000 ticks, the random scripts 1500 (RANDOM_TICKS=N
# shortens them, should the set grow too big). Fails, naming the trace, if a replay differs.
#
# On the generated stages (levels/gen-*.txt, written by `dagger-lab level mario --format marioai`)
# the random scripts are recorded as random:SEED:RETRIES (MarioTrace.java): a loss, or 300 ticks
# without getting further right, rewinds the run (40-160 ticks) and the script goes on on another
# seed, at most GEN_RETRIES times (default 1000; then the attempt that got furthest is kept), for at
# most GEN_RANDOM_TICKS ticks (default 3000). Deterministic too: their files come out the same.
#
# ONLY_MISSING=1 records only the traces whose inputs file does not exist yet: an existing inputs
# file (an A* recording cannot be made again) is kept and replayed, the replay must reproduce its
# CSV byte for byte (or writes the CSV, if that is missing), and its row is in the table as before.
set -euo pipefail
if [ $# -ne 3 ]; then
    echo "usage: $0 FRAMEWORK_DIR SAMPLES_DIR OUT_DIR" >&2
    exit 2
fi
framework=$1
samples=$2
out=$3
seconds=200
random_ticks=${RANDOM_TICKS:-1500}
gen_random_ticks=${GEN_RANDOM_TICKS:-3000}
gen_retries=${GEN_RETRIES:-1000}
astar_ticks=3000
only_missing=${ONLY_MISSING:-0}
command -v javac >/dev/null || { echo "javac not found: install a JDK (apt-get install default-jdk-headless)" >&2; exit 1; }
[ -d "$framework/src/engine" ] || { echo "$framework/src/engine not found: give a Mario-AI-Framework checkout" >&2; exit 1; }
here=$(cd "$(dirname "$0")" && pwd)
own_levels=$here/../../crates/platformer/tests/traces/levels
levels=("$samples"/*.txt "$own_levels"/*.txt)
for level in "${levels[@]}"; do
    [ -f "$level" ] || { echo "$level: no such level file" >&2; exit 1; }
done
mkdir -p "$out"
build=$(mktemp -d)
trap 'rm -rf "$build"' EXIT
find "$framework/src/engine" "$framework/src/agents/robinBaumgarten" "$framework/src/agents/human" -name '*.java' > "$build/sources"
echo "$here/MarioTrace.java" >> "$build/sources"
javac -nowarn -d "$build" @"$build/sources" >&2
trace() {
    java -Djava.awt.headless=true -cp "$build" MarioTrace "$@"
}
# One summary field (key=value) from a MarioTrace summary line.
field() {
    tr ' ' '\n' <<<"$2" | sed -n "s/^$1=//p"
}
# A recording's summary less what only a recording reports (down_masked, rewinds): the replay's.
replay_part() {
    sed -e 's/ down_masked=[0-9]*$//' -e 's/ rewinds=[0-9]*$//' <<<"$1"
}

echo "| trace | ticks | ending | mode changes | stomps | kicks | shell kills | fire kills | hurts | bumps | coins | reached (tile/exit) | enemies seen |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"
total=0
down=0
astar_recorded=0
made=0
kept=0
for level in "${levels[@]}"; do
    stem=$(basename "$level" .txt)
    if [[ $stem == gen-* ]]; then
        r1=random:1:$gen_retries:$gen_random_ticks
        r2=random:2:$gen_retries:$gen_random_ticks
    else
        r1=random:1:$random_ticks
        r2=random:2:$random_ticks
    fi
    for start in small:0 fire:2; do
        mode_name=${start%%:*}
        mode=${start#*:}
        for player in astar:astar:$astar_ticks random1:$r1 random2:$r2; do
            name=${player%%:*}
            rest=${player#*:}
            agent=${rest%:*}
            ticks=${rest##*:}
            base=$out/$stem.$mode_name.$name
            if [ "$only_missing" = 1 ] && [ -f "$base.inputs" ]; then
                replayed=$(trace replay "$level" $seconds "$mode" "$base.inputs" "$build/replayed.csv")
                if [ ! -f "$base.csv" ]; then
                    cp "$build/replayed.csv" "$base.csv"
                elif ! cmp -s "$build/replayed.csv" "$base.csv"; then
                    echo "$base: replaying the kept inputs does not give the kept CSV:" >&2
                    diff "$base.csv" "$build/replayed.csv" | head -20 >&2
                    exit 1
                fi
                kept=$((kept + 1))
                echo "$stem.$mode_name.$name (kept): $replayed" >&2
            else
                recorded=$(trace record "$level" $seconds "$mode" "$agent" "$ticks" "$base.inputs" "$build/recorded.csv")
                replayed=$(trace replay "$level" $seconds "$mode" "$base.inputs" "$base.csv")
                if ! cmp -s "$build/recorded.csv" "$base.csv"; then
                    echo "$base: the replay's trace differs from the recorded run's:" >&2
                    diff "$build/recorded.csv" "$base.csv" | head -20 >&2
                    exit 1
                fi
                # The recording's summary carries down_masked or rewinds, the replay's is otherwise
                # the same.
                if [ "$(replay_part "$recorded")" != "$replayed" ]; then
                    echo "$base: the replay's summary differs from the recording's:" >&2
                    echo "  recorded: $recorded" >&2
                    echo "  replayed: $replayed" >&2
                    exit 1
                fi
                if [ "$agent" = astar ]; then
                    down=$((down + $(field down_masked "$recorded")))
                    astar_recorded=$((astar_recorded + 1))
                fi
                made=$((made + 1))
                echo "$stem.$mode_name.$name: $recorded" >&2
            fi
            n=$(field ticks "$replayed")
            total=$((total + n))
            echo "| $stem.$mode_name.$name | $n | $(field ending "$replayed") | $(field mode_changes "$replayed")" \
                "| $(field stomp_kill "$replayed") | $(field kick "$replayed") | $(field shell_kill "$replayed")" \
                "| $(field fire_kill "$replayed") | $(field hurt "$replayed") | $(field bump "$replayed")" \
                "| $(field coins "$replayed") | $(field max_tile_x "$replayed")" \
                "| $(field enemies_seen "$replayed" | sed 's/+/, /g') |"
        done
    done
done
echo
if [ "$only_missing" = 1 ]; then
    echo "Total: $total ticks in $((made + kept)) traces on ${#levels[@]} levels ($made recorded now, $kept kept);" \
        "the A* pressed DOWN $down times (masked) in the $astar_recorded games recorded now."
else
    echo "Total: $total ticks in ${#levels[@]} levels; the A* pressed DOWN $down times (masked)."
fi
echo "$out: $(du -sh "$out" | cut -f1) on disk (du -sh), $(du -sb "$out" | cut -f1) bytes (du -sb)" >&2
