// Plays Mario AI Framework level files with the framework's own A* agent (robinBaumgarten),
// headless, and prints one CSV row per file, so the lab's planner can be compared with it on the
// same files (tools/marioai/astar_corpus.sh builds and runs this; see docs/marioai-levels.md,
// "Measured on the framework's corpus").
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Collections;

import engine.core.MarioAgent;
import engine.core.MarioAgentEvent;
import engine.core.MarioForwardModel;
import engine.core.MarioGame;
import engine.core.MarioResult;
import engine.core.MarioTimer;

public class AStarCorpus {
    /** The agent, with the wall-clock time of every decision recorded. */
    static class Timed implements MarioAgent {
        final MarioAgent inner = new agents.robinBaumgarten.Agent();
        final ArrayList<Double> millis = new ArrayList<>();

        public void initialize(MarioForwardModel model, MarioTimer timer) {
            inner.initialize(model, timer);
        }

        public boolean[] getActions(MarioForwardModel model, MarioTimer timer) {
            long start = System.nanoTime();
            boolean[] actions = inner.getActions(model, timer);
            millis.add((System.nanoTime() - start) / 1e6);
            return actions;
        }

        public String getAgentName() {
            return inner.getAgentName();
        }
    }

    /** How a game ended: win, timeout, pit (Mario left the level through its bottom) or hurt. */
    static String ending(MarioResult result) {
        switch (result.getGameStatus()) {
            case WIN:
                return "win";
            case TIME_OUT:
                return "timeout";
            default:
                ArrayList<MarioAgentEvent> events = result.getAgentEvents();
                float lastY = events.isEmpty() ? 0 : events.get(events.size() - 1).getMarioY();
                // The world ends the game once Mario is 32 pixels below the level (16 rows of 16).
                return lastY > 16 * 16 ? "pit" : "hurt";
        }
    }

    public static void main(String[] args) throws Exception {
        if (args.length < 2) {
            System.err.println("usage: AStarCorpus TIME_LIMIT_SECONDS LEVEL_FILE...");
            System.exit(2);
        }
        int seconds = Integer.parseInt(args[0]);
        // The agent searches until a 40 ms wall-clock budget a tick runs out, so a cold JVM plays
        // worse: one unrecorded game first lets the JIT compile the search.
        new MarioGame().runGame(new Timed(), new String(Files.readAllBytes(Paths.get(args[1]))),
                seconds, 0, false);
        System.out.println("level,status,ending,completion,ticks,median_ms,max_ms,total_ms");
        for (int i = 1; i < args.length; i++) {
            String level = new String(Files.readAllBytes(Paths.get(args[i])));
            Timed agent = new Timed();
            MarioResult result = new MarioGame().runGame(agent, level, seconds, 0, false);
            ArrayList<Double> sorted = new ArrayList<>(agent.millis);
            Collections.sort(sorted);
            double median = sorted.isEmpty() ? 0 : sorted.get(sorted.size() / 2);
            double max = sorted.isEmpty() ? 0 : sorted.get(sorted.size() - 1);
            double total = 0;
            for (double ms : sorted) {
                total += ms;
            }
            System.out.printf("%s,%s,%s,%.4f,%d,%.3f,%.3f,%.1f%n", args[i], result.getGameStatus(),
                    ending(result),
                    Math.min(1.0f, result.getCompletionPercentage()), sorted.size(), median, max,
                    total);
        }
    }
}
