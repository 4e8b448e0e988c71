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
#   tools/marioai/traces.sh FRAMEWORK_DIR SAMPLES_DIR OUT_DIR > table.md
#
# e.g. tools/marioai/traces.sh ../ref/fw ../shared/data/marioai crates/platformer/tests/traces
# (SAMPLES_DIR holds the framework's sample levels, which the repository does not commit). The
# game runs 200 seconds; the A* plays at most 3000 ticks, the random scripts 1500 (RANDOM_TICKS=N
# shortens them, should the set grow too big). Fails, naming the trace, if a replay differs.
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
astar_ticks=3000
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

echo "| trace | ticks | ending | mode changes | stomps | kicks | shell kills | fire kills | hurts | bumps | coins | reached (tile/exit) | enemies seen |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"
total=0
down=0
for level in "${levels[@]}"; do
    stem=$(basename "$level" .txt)
    for start in small:0 fire:2; do
        mode_name=${start%%:*}
        mode=${start#*:}
        for player in astar:astar:$astar_ticks random1:random:1:$random_ticks random2:random:2:$random_ticks; do
            name=${player%%:*}
            rest=${player#*:}
            agent=${rest%:*}
            ticks=${rest##*:}
            base=$out/$stem.$mode_name.$name
            recorded=$(trace record "$level" $seconds "$mode" "$agent" "$ticks" "$base.inputs" "$build/recorded.csv")
            replayed=$(trace replay "$level" $seconds "$mode" "$base.inputs" "$base.csv")
            if ! cmp -s "$build/recorded.csv" "$base.csv"; then
                echo "$base: the replay's trace differs from the recorded run's:" >&2
                diff "$build/recorded.csv" "$base.csv" | head -20 >&2
                exit 1
            fi
            # The recording's summary carries down_masked, the replay's is otherwise the same.
            if [ "${recorded% down_masked=*}" != "$replayed" ]; then
                echo "$base: the replay's summary differs from the recording's:" >&2
                echo "  recorded: $recorded" >&2
                echo "  replayed: $replayed" >&2
                exit 1
            fi
            if [ "$agent" = astar ]; then
                down=$((down + $(field down_masked "$recorded")))
            fi
            echo "$stem.$mode_name.$name: $recorded" >&2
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
echo "Total: $total ticks in ${#levels[@]} levels; the A* pressed DOWN $down times (masked)."
echo "$out: $(du -sh "$out" | cut -f1) on disk (du -sh), $(du -sb "$out" | cut -f1) bytes (du -sb)" >&2
