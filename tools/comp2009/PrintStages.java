// Prints stages of the 2009 Mario AI competition's generator
// (rictic/Mario-AI-Competition-2009, ch.idsia.mario.engine.level.LevelGenerator, overground,
// 320 x 15) in the text that platformer::comp2009::Stage2009::to_text writes: a header, the rows
// top to bottom as two hex digits a cell, then the enemies (column row kind winged), by column
// then row. Arguments: pairs of seed and difficulty. Built and run by stages.sh.
import ch.idsia.mario.engine.level.Level;
import ch.idsia.mario.engine.level.LevelGenerator;
import ch.idsia.mario.engine.level.SpriteTemplate;

import java.lang.reflect.Field;

public class PrintStages {
    public static void main(String[] args) throws Exception {
        Field winged = SpriteTemplate.class.getDeclaredField("winged");
        winged.setAccessible(true);
        StringBuilder out = new StringBuilder();
        for (int a = 0; a + 1 < args.length; a += 2) {
            long seed = Long.parseLong(args[a]);
            int difficulty = Integer.parseInt(args[a + 1]);
            Level level = LevelGenerator.createLevel(320, 15, seed, difficulty, LevelGenerator.TYPE_OVERGROUND);
            out.append("comp2009 seed ").append(seed).append(" difficulty ").append(difficulty)
                .append(" width ").append(level.width).append(" height ").append(level.height)
                .append(" exit ").append(level.xExit).append(' ').append(level.yExit).append('\n');
            for (int y = 0; y < level.height; y++) {
                for (int x = 0; x < level.width; x++) {
                    out.append(String.format("%02x", level.map[x][y] & 0xff));
                }
                out.append('\n');
            }
            StringBuilder enemies = new StringBuilder();
            int count = 0;
            for (int x = 0; x < level.width; x++) {
                for (int y = 0; y < level.height; y++) {
                    SpriteTemplate t = level.getSpriteTemplate(x, y);
                    if (t != null) {
                        count++;
                        enemies.append(x).append(' ').append(y).append(' ').append(t.getType())
                            .append(' ').append(winged.getBoolean(t) ? 1 : 0).append('\n');
                    }
                }
            }
            out.append("enemies ").append(count).append('\n').append(enemies);
        }
        System.out.print(out);
    }
}
