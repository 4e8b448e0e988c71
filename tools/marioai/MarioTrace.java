// Reference traces of the Mario AI Framework's game under recorded buttons, so that the Rust port
// of its engine (crates/platformer) can be replayed against it tick by tick. tools/marioai/traces.sh
// builds this with the framework's sources and makes the set in crates/platformer/tests/traces/
// (see the README there). Needs a JDK; run by hand as
//
//   java -cp BUILD MarioTrace replay LEVEL SECONDS MODE INPUTS OUT_CSV
//   java -cp BUILD MarioTrace record LEVEL SECONDS MODE AGENT MAX_TICKS OUT_INPUTS [OUT_CSV]
//
// where BUILD holds the framework's engine, agents/robinBaumgarten and agents/human (MarioGame
// needs it) compiled with this file.
//
// An inputs file has one line per tick, exactly four characters 0/1 for left, right, jump, speed,
// each line newline-terminated (the framework's DOWN button is always false). A trace CSV has the
// header tick,x,y,mode,on_ground and one row after each tick's MarioWorld.update, ticks counted
// from 1 (tick 1 = the first inputs line): x, y = world.mario.x, world.mario.y printed with
// Float.toString (exact round trip), mode 0 small, 1 big, 2 fire, on_ground 0/1. A replay stops
// after the tick in which world.gameStatus leaves RUNNING (win, lose, time-out) or when the inputs
// end; a recording stops at the game's end or after MAX_TICKS ticks.
//
// The game is set up as MarioGame.gameLoop does: new MarioWorld(null), visuals false,
// initializeLevel(text, 1000 * SECONDS), mario.isLarge = MODE > 0, mario.isFire = MODE > 1, then one
// update with no buttons (no row), then one update per tick. Level text is read as the framework's
// PlayLevel reads it: new String(Files.readAllBytes(path)).
//
// AGENT is "astar" (the framework's agents.robinBaumgarten.Agent, given a MarioForwardModel of a
// clone of the world and a MarioTimer(MarioGame.maxTime) each tick, as gameLoop does; its DOWN is
// masked to false before the world gets the buttons, and the file records what the world got) or
// "random:SEED" (a script on java.util.Random(SEED), below). Recording runs the same loop over
// MarioWorld as the replay (only the buttons' source differs), and may write the recorded run's own
// CSV, so that traces.sh can check that the replay reproduces it byte for byte. The A* searches
// against a 40 ms wall clock a tick, so its recordings are not reproducible: the inputs file is the
// record. Both subcommands print one line of key=value fields about the run on stdout.
//
// "random:SEED:RETRIES" is the same script with rewinds, for longer runs: when the game is lost, or
// Mario has got no further right for STALL_TICKS (300) ticks, the recording keeps its inputs up to
// REWIND_TICKS (40) ticks before the loss (before the stall's last gain; 80, 120, 160 after a second,
// third, fourth failure that got no further right than the furthest attempt so far, then 40 again),
// rebuilds the world by replaying them from a fresh one (so the run is exactly what a replay of the
// file gives; MarioWorld.clone is not used), and goes on with a fresh script on
// java.util.Random(SEED * 1000003 + n) for the n-th rewind. After RETRIES rewinds the attempt that got
// furthest right is the record. The script itself still sees only the present; the rewinds are the
// recorder's, and are deterministic too (same file every time). The summary adds rewinds=N.
import java.io.IOException;
import java.lang.reflect.Field;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.Random;
import java.util.TreeMap;
import java.util.TreeSet;

import engine.core.MarioAgent;
import engine.core.MarioEvent;
import engine.core.MarioForwardModel;
import engine.core.MarioGame;
import engine.core.MarioSprite;
import engine.core.MarioTimer;
import engine.core.MarioWorld;
import engine.helper.EventType;
import engine.helper.GameStatus;
import engine.helper.MarioActions;
import engine.helper.SpriteType;
import engine.helper.TileFeature;

public class MarioTrace {
    static final int LEFT = MarioActions.LEFT.getValue();
    static final int RIGHT = MarioActions.RIGHT.getValue();
    static final int DOWN = MarioActions.DOWN.getValue();
    static final int SPEED = MarioActions.SPEED.getValue();
    static final int JUMP = MarioActions.JUMP.getValue();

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

    static int mode(MarioWorld world) {
        return world.mario.isFire ? 2 : world.mario.isLarge ? 1 : 0;
    }

    /** One inputs line (without its newline) as the framework's five buttons, DOWN false. */
    static boolean[] parse(String line, int lineNumber) {
        if (line.length() != 4 || !line.matches("[01]{4}")) {
            throw new IllegalArgumentException("inputs line " + lineNumber + ": not four 0/1 characters: \"" + line + "\"");
        }
        boolean[] actions = new boolean[MarioActions.numberOfActions()];
        actions[LEFT] = line.charAt(0) == '1';
        actions[RIGHT] = line.charAt(1) == '1';
        actions[JUMP] = line.charAt(2) == '1';
        actions[SPEED] = line.charAt(3) == '1';
        return actions;
    }

    static String format(boolean[] actions) {
        return (actions[LEFT] ? "1" : "0") + (actions[RIGHT] ? "1" : "0") + (actions[JUMP] ? "1" : "0")
                + (actions[SPEED] ? "1" : "0");
    }

    static List<String> readInputs(String path) throws IOException {
        String text = new String(Files.readAllBytes(Paths.get(path)), StandardCharsets.US_ASCII);
        List<String> lines = new ArrayList<>();
        if (text.isEmpty()) {
            return lines;
        }
        if (!text.endsWith("\n")) {
            throw new IllegalArgumentException(path + ": the last line has no newline");
        }
        int start = 0;
        while (start < text.length()) {
            int end = text.indexOf('\n', start);
            lines.add(text.substring(start, end));
            start = end + 1;
        }
        return lines;
    }

    /** Runs ticks, writes the CSV rows, and keeps the numbers that the summary line reports. */
    static class Run {
        final MarioWorld world;
        final StringBuilder csv = new StringBuilder("tick,x,y,mode,on_ground\n");
        final StringBuilder inputs = new StringBuilder();
        final TreeMap<String, Integer> events = new TreeMap<>();
        final TreeSet<String> enemiesSeen = new TreeSet<>();
        int ticks = 0;
        int modeChanges = 0;
        int lastMode;
        float maxX;
        /** The tick that last moved maxX (0: none yet). */
        int gainTick = 0;

        Run(MarioWorld world) {
            this.world = world;
            this.lastMode = mode(world);
            this.maxX = world.mario.x;
            for (EventType type : new EventType[]{EventType.STOMP_KILL, EventType.SHELL_KILL, EventType.FIRE_KILL,
                    EventType.FALL_KILL, EventType.KICK, EventType.HURT, EventType.BUMP, EventType.COLLECT}) {
                events.put(type.name().toLowerCase(), 0);
            }
        }

        boolean running() {
            return world.gameStatus == GameStatus.RUNNING;
        }

        void tick(boolean[] actions) {
            int before = world.currentTick;
            world.update(actions);
            ticks++;
            // A tick paused by a power change (world.pauseTimer) or ended by the clock returns before
            // the world clears lastFrameEvents, so only ticks that ran count their events.
            if (world.currentTick != before) {
                for (MarioEvent event : world.lastFrameEvents) {
                    String name = EventType.values()[event.getEventType() - 1].name().toLowerCase();
                    events.merge(name, 1, Integer::sum);
                }
            }
            for (MarioSprite enemy : world.getEnemies()) {
                enemiesSeen.add(enemy.type.name().toLowerCase());
            }
            int mode = mode(world);
            if (mode != lastMode) {
                modeChanges++;
                lastMode = mode;
            }
            if (world.mario.x > maxX) {
                maxX = world.mario.x;
                gainTick = ticks;
            }
            inputs.append(format(actions)).append('\n');
            csv.append(ticks).append(',').append(Float.toString(world.mario.x)).append(',')
                    .append(Float.toString(world.mario.y)).append(',').append(mode).append(',')
                    .append(world.mario.onGround ? 1 : 0).append('\n');
        }

        String ending() {
            switch (world.gameStatus) {
                case WIN:
                    return "win";
                case TIME_OUT:
                    return "time-out";
                case LOSE:
                    // The world ends the game once Mario is 32 pixels below the level.
                    return world.mario.y > world.level.height ? "lose-pit" : "lose-hurt";
                default:
                    return "inputs-ended";
            }
        }

        String summary() {
            StringBuilder s = new StringBuilder();
            s.append("ticks=").append(ticks).append(" ending=").append(ending())
                    .append(" mode_changes=").append(modeChanges).append(" final_mode=").append(mode(world))
                    .append(" max_tile_x=").append((int) (maxX / 16)).append("/").append(world.level.exitTileX)
                    .append(" coins=").append(world.coins);
            for (String key : events.keySet()) {
                if (!key.equals("jump") && !key.equals("land") && !key.equals("win") && !key.equals("lose")) {
                    s.append(' ').append(key).append('=').append(events.get(key));
                }
            }
            s.append(" enemies_seen=").append(enemiesSeen.isEmpty() ? "none" : String.join("+", enemiesSeen));
            return s.toString();
        }
    }

    /** The buttons a recording presses, from the world it sees. */
    interface Player {
        boolean[] next(MarioWorld world);
    }

    /** The framework's A*, called as MarioGame.gameLoop calls an agent. */
    static class AStarPlayer implements Player {
        final MarioAgent agent = new agents.robinBaumgarten.Agent();
        int downPresses = 0;

        AStarPlayer(MarioWorld world) {
            agent.initialize(new MarioForwardModel(world.clone()), new MarioTimer(MarioGame.maxTime));
        }

        public boolean[] next(MarioWorld world) {
            boolean[] pressed = agent.getActions(new MarioForwardModel(world.clone()), new MarioTimer(MarioGame.maxTime));
            boolean[] actions = new boolean[MarioActions.numberOfActions()];
            for (int i = 0; i < actions.length; i++) {
                actions[i] = pressed[i];
            }
            if (actions[DOWN]) {
                downPresses++;
                actions[DOWN] = false;
            }
            return actions;
        }
    }

    /**
     * A seeded script that makes progress and meets things: right in runs of 20-99 ticks most of
     * the time, now and then a short run left or standing still (a new run starts only on the
     * ground); speed toggled in runs of 8-59 ticks (a fire Mario throws a fireball at each press);
     * jump presses of 1-16 ticks, each followed by 1-3 released ticks (the framework jumps again
     * only after a release on the ground), started at random (7% a tick), held 12-16 ticks when
     * Mario has not moved right for 12 ticks while going right (a wall or a pipe), and started on
     * the ground with 60% a tick when a pit is 8-40 pixels ahead or 40% when an enemy is 16-48
     * (then held 12-16 ticks with speed on, a running jump), or 50% when a block Mario can bump is
     * 2-4 tiles above him. A still shell within 80 pixels (and 24 of height) or a power-up within
     * 160 is walked to (to kick it, to take it) for up to 90 ticks with 60%, decided once for each. So
     * Mario clears most things, kicks shells, bumps blocks, and sometimes dies. It sees only the
     * world as it is (reading MarioWorld's private sprite list), never the future.
     */
    static class RandomPlayer implements Player {
        static final Field SPRITES;

        static {
            try {
                SPRITES = MarioWorld.class.getDeclaredField("sprites");
                SPRITES.setAccessible(true);
            } catch (NoSuchFieldException e) {
                throw new IllegalStateException(e);
            }
        }

        final Random random;
        int dir = 1, runLeft = 0;
        boolean speed = false;
        int speedLeft = 0;
        int jumpLeft = 0, restLeft = 0;
        int stuck = 0;
        boolean running = false;
        float lastX = Float.NaN;
        MarioSprite decidedFor = null;
        boolean seeking = false;
        int seekLeft = 0;

        RandomPlayer(long seed) {
            random = new Random(seed);
        }

        /** Whether column xTile has nothing to stand on below row yTile. */
        static boolean pit(MarioWorld world, int xTile, int yTile) {
            for (int y = Math.max(0, yTile); y < world.level.tileHeight; y++) {
                if (world.level.isBlocking(xTile, y, 0, 1)) {
                    return false;
                }
            }
            return true;
        }

        /** Whether a pit is 8-40 pixels ahead of Mario, going dir. */
        static boolean pitAhead(MarioWorld world, int dir) {
            for (int d = 8; d <= 40 && dir != 0; d += 8) {
                if (pit(world, (int) ((world.mario.x + dir * d) / 16), (int) (world.mario.y / 16) + 1)) {
                    return true;
                }
            }
            return false;
        }

        /** Whether a block that bumps (a ? block, a brick, a hidden block) is 2-4 tiles above Mario. */
        static boolean blockAbove(MarioWorld world) {
            int xTile = (int) (world.mario.x / 16), yTile = (int) (world.mario.y / 16);
            for (int y = yTile - 4; y <= yTile - 2; y++) {
                ArrayList<TileFeature> features = TileFeature.getTileType(world.level.getBlock(xTile, y));
                if (features.contains(TileFeature.BUMPABLE) || features.contains(TileFeature.BREAKABLE)) {
                    return true;
                }
            }
            return false;
        }

        /** The nearest still shell (80 pixels away at most, 24 of height) or power-up (160), or null. */
        static MarioSprite target(MarioWorld world) {
            List<?> sprites;
            try {
                sprites = (List<?>) SPRITES.get(world);
            } catch (IllegalAccessException e) {
                throw new IllegalStateException(e);
            }
            MarioSprite best = null;
            for (Object o : sprites) {
                MarioSprite sprite = (MarioSprite) o;
                float dx = Math.abs(sprite.x - world.mario.x);
                boolean shell = sprite.type == SpriteType.SHELL && sprite.facing == 0 && dx <= 80
                        && Math.abs(sprite.y - world.mario.y) < 24;
                boolean powerUp = (sprite.type == SpriteType.MUSHROOM || sprite.type == SpriteType.FIRE_FLOWER
                        || sprite.type == SpriteType.LIFE_MUSHROOM) && dx <= 160;
                if ((shell || powerUp) && sprite.alive && (best == null || dx < Math.abs(best.x - world.mario.x))) {
                    best = sprite;
                }
            }
            return best;
        }

        /** Whether an enemy is 16-48 pixels ahead of Mario, going dir, and near his height. */
        static boolean enemyAhead(MarioWorld world, int dir) {
            for (MarioSprite enemy : world.getEnemies()) {
                float ahead = (enemy.x - world.mario.x) * dir;
                if (dir != 0 && ahead >= 16 && ahead <= 48 && Math.abs(enemy.y - world.mario.y) < 32) {
                    return true;
                }
            }
            return false;
        }

        public boolean[] next(MarioWorld world) {
            if (runLeft <= 0 && world.mario.onGround) {
                double r = random.nextDouble();
                if (r < 0.78) {
                    dir = 1;
                    runLeft = 20 + random.nextInt(80);
                } else if (r < 0.9) {
                    dir = -1;
                    runLeft = 4 + random.nextInt(20);
                } else {
                    dir = 0;
                    runLeft = 2 + random.nextInt(15);
                }
            }
            runLeft--;
            if (speedLeft <= 0) {
                speed = !speed;
                speedLeft = 8 + random.nextInt(52);
            }
            speedLeft--;

            MarioSprite target = target(world);
            if (target != null && target != decidedFor && world.mario.onGround) {
                decidedFor = target;
                seeking = random.nextDouble() < 0.6;
                seekLeft = 90;
            }
            boolean seek = seeking && target == decidedFor && target != null && seekLeft-- > 0;
            int goal = dir;
            if (seek) {
                // Under a power-up that is still on its block, wait for it to come down.
                goal = Math.abs(target.x - world.mario.x) <= 6 ? 0 : target.x > world.mario.x ? 1 : -1;
            }

            float x = world.mario.x;
            stuck = goal == 1 && !(x > lastX + 0.5f) ? stuck + 1 : 0;
            lastX = x;

            boolean jump;
            if (jumpLeft > 0) {
                jump = true;
                if (--jumpLeft == 0) {
                    restLeft = 1 + random.nextInt(3);
                    running = false;
                }
            } else if (restLeft > 0) {
                jump = false;
                restLeft--;
            } else if (stuck >= 12) {
                jump = true;
                jumpLeft = 11 + random.nextInt(5);
                stuck = 0;
            } else if (world.mario.onGround && (pitAhead(world, goal) && random.nextDouble() < 0.6
                    || enemyAhead(world, goal) && random.nextDouble() < 0.4)) {
                jump = true;
                jumpLeft = 11 + random.nextInt(5);
                running = true;
            } else if (seek) {
                jump = false;
            } else if (world.mario.onGround && blockAbove(world) && random.nextDouble() < 0.5) {
                jump = true;
                jumpLeft = 11 + random.nextInt(5);
            } else if (random.nextDouble() < 0.07) {
                jump = true;
                jumpLeft = random.nextInt(16);
                if (jumpLeft == 0) {
                    restLeft = 1 + random.nextInt(3);
                }
            } else {
                jump = false;
            }

            boolean[] actions = new boolean[MarioActions.numberOfActions()];
            actions[LEFT] = goal == -1;
            actions[RIGHT] = goal == 1;
            actions[JUMP] = jump;
            actions[SPEED] = speed || running;
            return actions;
        }
    }

    static String readLevel(String path) throws IOException {
        return new String(Files.readAllBytes(Paths.get(path)));
    }

    static void write(String path, CharSequence text) throws IOException {
        Files.write(Paths.get(path), text.toString().getBytes(StandardCharsets.US_ASCII));
    }

    static void replay(String[] args) throws IOException {
        String level = readLevel(args[1]);
        int seconds = Integer.parseInt(args[2]);
        int mode = Integer.parseInt(args[3]);
        List<String> lines = readInputs(args[4]);
        Run run = new Run(newWorld(level, seconds, mode));
        for (int i = 0; i < lines.size() && run.running(); i++) {
            run.tick(parse(lines.get(i), i + 1));
        }
        write(args[5], run.csv);
        String unused = run.ticks < lines.size() ? " unused_inputs=" + (lines.size() - run.ticks) : "";
        System.out.println(run.summary() + unused);
    }

    static void record(String[] args) throws IOException {
        String level = readLevel(args[1]);
        int seconds = Integer.parseInt(args[2]);
        int mode = Integer.parseInt(args[3]);
        String agent = args[4];
        int maxTicks = Integer.parseInt(args[5]);
        if (agent.equals("astar")) {
            // The A* searches until a 40 ms wall-clock budget a tick runs out, so a cold JVM plays
            // worse: an unrecorded game first lets the JIT compile the search.
            MarioWorld warm = newWorld(level, seconds, mode);
            Player warmPlayer = new AStarPlayer(warm);
            for (int i = 0; i < 300 && warm.gameStatus == GameStatus.RUNNING; i++) {
                warm.update(warmPlayer.next(warm));
            }
        }
        MarioWorld world = newWorld(level, seconds, mode);
        Player player;
        long seed = 0;
        int retries = 0;
        if (agent.equals("astar")) {
            player = new AStarPlayer(world);
        } else if (agent.matches("random:-?[0-9]+(:[0-9]+)?")) {
            String[] parts = agent.split(":");
            seed = Long.parseLong(parts[1]);
            retries = parts.length > 2 ? Integer.parseInt(parts[2]) : 0;
            player = new RandomPlayer(seed);
        } else {
            throw new IllegalArgumentException("AGENT is astar, random:SEED or random:SEED:RETRIES, not " + agent);
        }
        Run run = new Run(world);
        int rewinds = 0, lossesHere = 0;
        float furthest = Float.NEGATIVE_INFINITY;
        String best = null;
        float bestX = Float.NEGATIVE_INFINITY;
        while (true) {
            while (run.running() && run.ticks < maxTicks
                    && !(retries > 0 && run.ticks - run.gainTick >= STALL_TICKS)) {
                run.tick(player.next(run.world));
            }
            boolean stalled = run.running() && run.ticks < maxTicks;
            if (!(run.world.gameStatus == GameStatus.LOSE || stalled) || retries == 0) {
                break;
            }
            if (run.maxX > bestX) {
                bestX = run.maxX;
                best = run.inputs.toString();
            }
            if (rewinds >= retries) {
                // Out of retries: the attempt that got furthest (the first of those) is the record.
                run = rebuild(level, seconds, mode, best, Integer.MAX_VALUE);
                break;
            }
            // Rewind: keep the inputs up to REWIND_TICKS ticks before the loss, or before the stall's
            // last gain (2, 3, 4 times that after further failures that got no further right than
            // the furthest attempt so far, then once again), rebuild the world by replaying them
            // from the start (exact, unlike MarioWorld.clone), and go on with a fresh script on
            // another seed.
            if (run.maxX > furthest) {
                furthest = run.maxX;
                lossesHere = 1;
            } else {
                lossesHere++;
            }
            int keep = Math.max(0, (stalled ? run.gainTick : run.ticks) - REWIND_TICKS * (1 + (lossesHere - 1) % 4));
            run = rebuild(level, seconds, mode, run.inputs.toString(), keep);
            rewinds++;
            player = new RandomPlayer(seed * 1_000_003L + rewinds);
        }
        write(args[6], run.inputs);
        if (args.length > 7) {
            write(args[7], run.csv);
        }
        String extra = player instanceof AStarPlayer ? " down_masked=" + ((AStarPlayer) player).downPresses
                : retries > 0 ? " rewinds=" + rewinds : "";
        System.out.println(run.summary() + extra);
    }

    /** A fresh run that has played the first `ticks` lines (at most) of `inputs`. */
    static Run rebuild(String level, int seconds, int mode, String inputs, int ticks) {
        Run run = new Run(newWorld(level, seconds, mode));
        String[] lines = inputs.isEmpty() ? new String[0] : inputs.split("\n");
        for (int i = 0; i < lines.length && i < ticks; i++) {
            run.tick(parse(lines[i], i + 1));
        }
        return run;
    }

    /** How far back (in ticks) a random:SEED:RETRIES recording rewinds after its first loss at a place. */
    static final int REWIND_TICKS = 40;

    /** A random:SEED:RETRIES attempt that has got no further right for this many ticks has failed too. */
    static final int STALL_TICKS = 300;

    public static void main(String[] args) throws Exception {
        if (args.length == 6 && args[0].equals("replay")) {
            replay(args);
        } else if ((args.length == 7 || args.length == 8) && args[0].equals("record")) {
            record(args);
        } else {
            System.err.println("usage: MarioTrace replay LEVEL SECONDS MODE INPUTS OUT_CSV\n"
                    + "       MarioTrace record LEVEL SECONDS MODE astar|random:SEED[:RETRIES] MAX_TICKS OUT_INPUTS [OUT_CSV]");
            System.exit(2);
        }
    }
}
