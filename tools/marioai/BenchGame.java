// A headless speed benchmark of the Mario AI Framework's game (its engine, src/engine/), one thread,
// so that the Rust port of it (crates/platformer) can be timed against the original on the same
// recorded buttons. Needs a JDK; build it with the framework's engine and agents/human (MarioGame
// needs it), as tools/marioai/traces.sh does, and run it by hand as
//
//   build=$(mktemp -d)
//   { find FRAMEWORK_DIR/src/engine FRAMEWORK_DIR/src/agents/human -name '*.java'
//     echo tools/marioai/BenchGame.java; } > "$build/sources"
//   javac -nowarn -d "$build" @"$build/sources"
//   java -Djava.awt.headless=true -cp "$build" BenchGame REPEATS SECONDS MODE LEVEL INPUTS [LEVEL INPUTS ...]
//
// e.g. with the A* traces of crates/platformer/tests/traces/ (each <stem>.small.astar.inputs with
// its level, levels/<stem>.txt there or ../shared/data/marioai/<stem>.txt for the framework's
// samples), REPEATS 5, SECONDS 200, MODE 0. MODE (0 small, 1 big, 2 fire) applies to every pair.
// Level and inputs files are read as tools/marioai/MarioTrace.java reads them: the level as the
// framework's PlayLevel does, new String(Files.readAllBytes(path)); an inputs file has one line per
// tick of exactly four characters 0/1 for left, right, jump, speed, each newline-terminated (the
// framework's DOWN button is always false).
//
// A world is set up as MarioGame.gameLoop does (and MarioTrace): new MarioWorld(null), visuals
// false, initializeLevel(text, 1000 * SECONDS), mario.isLarge = MODE > 0, mario.isFire = MODE > 1,
// then one update with no buttons. Two measurements, each run twice untimed first so that the JIT
// compiles the game (-Dbench.warmup=N runs each N times instead), then REPEATS times timed:
//
//   game loop      one pass = for every pair, world.update(keys[t]) for each tick t until
//                  world.gameStatus leaves RUNNING or the inputs end (the ticks MarioTrace replay
//                  runs). The fresh worlds of a pass are all set up before its clock starts, so the
//                  setup (level parsing, the initial update) is not timed.
//   forward model  what a planner does per node: a snapshot world.clone() is recorded, untimed,
//                  before each tick of each pair's game loop, with that tick's keys; one pass =
//                  for every snapshot, MarioWorld w = snapshot.clone(); w.update(keys).
//
// Each reports the median over the REPEATS passes of its rate (ticks or advances a second, by
// System.nanoTime); System.gc() runs before each pass's clock starts, so that no pass pays for
// the garbage of the setup or of the pass before it (a pass's own allocation, the clones above
// all, stays timed). Prints exactly one line of JSON on stdout,
//
//   {"ticks": N, "game_ticks_per_sec": X, "forward_per_sec": Y, "repeats": R, "java": "17.0.x"}
//
// where N is the ticks of one pass (the forward model advances as many snapshots), and one line on
// stderr with the blackhole (Mario's x summed over the worlds updated, so that the JIT keeps the
// work) and each pass's rate.
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;

import engine.core.MarioWorld;
import engine.helper.GameStatus;
import engine.helper.MarioActions;

public class BenchGame {
    static final int LEFT = MarioActions.LEFT.getValue();
    static final int RIGHT = MarioActions.RIGHT.getValue();
    static final int SPEED = MarioActions.SPEED.getValue();
    static final int JUMP = MarioActions.JUMP.getValue();

    /** Summed Mario x of every world the timed and untimed passes update, printed on stderr. */
    static double blackhole = 0;

    /** The world as MarioGame.gameLoop leaves it just before its first agent tick. */
    static MarioWorld newWorld(String levelText, int seconds, int mode) {
        MarioWorld world = new MarioWorld(null);
        world.visuals = false;
        world.initializeLevel(levelText, 1000 * seconds);
        world.mario.isLarge = mode > 0;
        world.mario.isFire = mode > 1;
        world.update(new boolean[MarioActions.numberOfActions()]);
        return world;
    }

    /** One inputs line (without its newline) as the framework's five buttons, DOWN false. */
    static boolean[] parse(String line, String path, int lineNumber) {
        if (line.length() != 4 || !line.matches("[01]{4}")) {
            throw new IllegalArgumentException(path + ": line " + lineNumber + ": not four 0/1 characters: \"" + line + "\"");
        }
        boolean[] actions = new boolean[MarioActions.numberOfActions()];
        actions[LEFT] = line.charAt(0) == '1';
        actions[RIGHT] = line.charAt(1) == '1';
        actions[JUMP] = line.charAt(2) == '1';
        actions[SPEED] = line.charAt(3) == '1';
        return actions;
    }

    static boolean[][] readInputs(String path) throws IOException {
        String text = new String(Files.readAllBytes(Paths.get(path)), StandardCharsets.US_ASCII);
        List<boolean[]> keys = new ArrayList<>();
        if (!text.isEmpty() && !text.endsWith("\n")) {
            throw new IllegalArgumentException(path + ": the last line has no newline");
        }
        int start = 0;
        while (start < text.length()) {
            int end = text.indexOf('\n', start);
            keys.add(parse(text.substring(start, end), path, keys.size() + 1));
            start = end + 1;
        }
        return keys.toArray(new boolean[0][]);
    }

    /** A level and its buttons, one boolean[5] a tick. */
    static class Pair {
        final String level;
        final boolean[][] keys;

        Pair(String level, boolean[][] keys) {
            this.level = level;
            this.keys = keys;
        }
    }

    /** A world just before a tick, with that tick's buttons. */
    static class Snapshot {
        final MarioWorld world;
        final boolean[] keys;

        Snapshot(MarioWorld world, boolean[] keys) {
            this.world = world;
            this.keys = keys;
        }
    }

    /** Runs one world through its buttons as MarioTrace replay does; returns the ticks updated. */
    static int play(MarioWorld world, boolean[][] keys) {
        int t = 0;
        while (t < keys.length && world.gameStatus == GameStatus.RUNNING) {
            world.update(keys[t]);
            t++;
        }
        blackhole += world.mario.x;
        return t;
    }

    /** One game-loop pass: fresh worlds set up untimed, then every pair played; returns ticks a second. */
    static double gamePass(List<Pair> pairs, int seconds, int mode, int expectedTicks) {
        MarioWorld[] worlds = new MarioWorld[pairs.size()];
        for (int i = 0; i < worlds.length; i++) {
            worlds[i] = newWorld(pairs.get(i).level, seconds, mode);
        }
        System.gc();
        long start = System.nanoTime();
        int ticks = 0;
        for (int i = 0; i < worlds.length; i++) {
            ticks += play(worlds[i], pairs.get(i).keys);
        }
        long elapsed = System.nanoTime() - start;
        if (ticks != expectedTicks) {
            throw new IllegalStateException("a game-loop pass ran " + ticks + " ticks, not " + expectedTicks);
        }
        return ticks / (elapsed / 1e9);
    }

    /** One forward-model pass: each snapshot cloned and advanced one tick; returns advances a second. */
    static double forwardPass(Snapshot[] snapshots) {
        double sum = 0;
        System.gc();
        long start = System.nanoTime();
        for (Snapshot s : snapshots) {
            MarioWorld w = s.world.clone();
            w.update(s.keys);
            sum += w.mario.x;
        }
        long elapsed = System.nanoTime() - start;
        blackhole += sum;
        return snapshots.length / (elapsed / 1e9);
    }

    static double median(double[] values) {
        double[] sorted = values.clone();
        Arrays.sort(sorted);
        int n = sorted.length;
        return n % 2 == 1 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2;
    }

    public static void main(String[] args) throws Exception {
        if (args.length < 5 || (args.length - 3) % 2 != 0) {
            System.err.println("usage: BenchGame REPEATS SECONDS MODE LEVEL INPUTS [LEVEL INPUTS ...]");
            System.exit(2);
        }
        int repeats = Integer.parseInt(args[0]);
        int seconds = Integer.parseInt(args[1]);
        int mode = Integer.parseInt(args[2]);
        int warmup = Integer.getInteger("bench.warmup", 2);
        if (repeats < 1 || mode < 0 || mode > 2 || warmup < 0) {
            throw new IllegalArgumentException("REPEATS is at least 1, MODE 0, 1 or 2, bench.warmup at least 0");
        }
        List<Pair> pairs = new ArrayList<>();
        for (int i = 3; i < args.length; i += 2) {
            pairs.add(new Pair(new String(Files.readAllBytes(Paths.get(args[i]))), readInputs(args[i + 1])));
        }

        // The snapshots, untimed: each pair's game loop, a clone before each tick.
        List<Snapshot> recorded = new ArrayList<>();
        int ticks = 0;
        for (Pair pair : pairs) {
            MarioWorld world = newWorld(pair.level, seconds, mode);
            int t = 0;
            while (t < pair.keys.length && world.gameStatus == GameStatus.RUNNING) {
                recorded.add(new Snapshot(world.clone(), pair.keys[t]));
                world.update(pair.keys[t]);
                t++;
            }
            ticks += t;
        }
        Snapshot[] snapshots = recorded.toArray(new Snapshot[0]);

        for (int i = 0; i < warmup; i++) {
            gamePass(pairs, seconds, mode, ticks);
            forwardPass(snapshots);
        }
        double[] game = new double[repeats];
        double[] forward = new double[repeats];
        for (int i = 0; i < repeats; i++) {
            game[i] = gamePass(pairs, seconds, mode, ticks);
        }
        for (int i = 0; i < repeats; i++) {
            forward[i] = forwardPass(snapshots);
        }

        System.err.println("blackhole=" + blackhole + " warmup=" + warmup + " game_passes="
                + Arrays.toString(game) + " forward_passes=" + Arrays.toString(forward));
        System.out.println("{\"ticks\": " + ticks + ", \"game_ticks_per_sec\": " + Math.round(median(game))
                + ", \"forward_per_sec\": " + Math.round(median(forward)) + ", \"repeats\": " + repeats
                + ", \"java\": \"" + System.getProperty("java.version") + "\"}");
    }
}
