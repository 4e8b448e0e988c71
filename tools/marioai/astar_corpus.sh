#!/usr/bin/env bash
# Builds the Mario AI Framework (a checkout of amidos2006/Mario-AI-Framework, given as its folder)
# with tools/marioai/AStarCorpus.java and plays level files with the framework's A* agent,
# headless. Needs a JDK (Debian: default-jdk-headless). Prints CSV on stdout.
#
#   tools/marioai/astar_corpus.sh FRAMEWORK_DIR TIME_LIMIT_SECONDS LEVEL_FILE... > astar.csv
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 FRAMEWORK_DIR TIME_LIMIT_SECONDS LEVEL_FILE..." >&2
    exit 2
fi
framework=$1
shift
command -v javac >/dev/null || { echo "javac not found: install a JDK (apt-get install default-jdk-headless)" >&2; exit 1; }
[ -d "$framework/src/engine" ] || { echo "$framework/src/engine not found: give a Mario-AI-Framework checkout" >&2; exit 1; }
build=$(mktemp -d)
trap 'rm -rf "$build"' EXIT
here=$(cd "$(dirname "$0")" && pwd)
find "$framework/src/engine" "$framework/src/agents/robinBaumgarten" "$framework/src/agents/human" -name '*.java' > "$build/sources"
echo "$here/AStarCorpus.java" >> "$build/sources"
javac -nowarn -d "$build" @"$build/sources" >&2
java -Djava.awt.headless=true -cp "$build" AStarCorpus "$@"
