#!/usr/bin/env bash
# Prints the 2009 competition generator's stages for pairs of seed and difficulty, the check of
# platformer::comp2009 (crates/platformer/tests/comp2009_stages.rs compares what it printed).
#   tools/comp2009/stages.sh COMPETITION_DIR SEED DIFFICULTY [SEED DIFFICULTY ...] > FILE
# COMPETITION_DIR: a checkout of rictic/Mario-AI-Competition-2009 (branch original, 953fbe7).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
competition=$1
shift
build=$(mktemp -d)
trap 'rm -rf "$build"' EXIT
# A copy of the engine's sources without its XML agent loader (wox, which needs an internal
# JDK API that Java 17 no longer has): the generator does not use it.
cp -r "$competition/src" "$build/src"
rm -rf "$build/src/wox"
find "$build/src/ch/idsia/scenarios" -name "*.java" ! -name MainRun.java -delete
sed -i -e '/import wox/d' -e 's/(Agent) Easy.load (name)/null/' \
  "$build/src/ch/idsia/ai/agents/RegisterableAgent.java"
javac -nowarn -encoding ISO-8859-1 -sourcepath "$build/src" -d "$build/classes" \
  "$here/PrintStages.java" 2>"$build/javac.log" || { cat "$build/javac.log" >&2; exit 1; }
java -cp "$build/classes" PrintStages "$@"
