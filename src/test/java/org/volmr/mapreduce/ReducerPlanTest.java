package org.volmr.mapreduce;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.SplittableRandom;
import org.apache.hadoop.conf.Configuration;
import org.junit.jupiter.api.Test;
import org.volmr.scene.Scene;
import org.volmr.scene.SceneSpec;
import org.volmr.testutil.TestMetas;
import org.volmr.volume.VolumeMeta;

/** The reducer plan: balanced, the same every time, carried through the configuration unchanged. */
class ReducerPlanTest {
  @Test
  void heaviestKeysFirstOntoTheLeastLoadedReducer() {
    // 7, 5, 4, 3, 3, 2 onto two reducers: 7 | 5, 4 -> 7+3 | 9, then 3 onto 9, 2 onto 10 or 12
    long[] loads = {3, 7, 0, 5, 2, 4, 3};
    int[] t = ReducerPlan.balance(loads, 7, 2);
    long[] sums = new long[2];
    for (int i = 0; i < loads.length; i++) {
      sums[t[i]] += loads[i];
    }
    assertEquals(0, t[1], "the heaviest key first, to reducer 0");
    assertEquals(1, t[3], "the next to the empty reducer 1");
    assertEquals(12, sums[0]);
    assertEquals(12, sums[1]);
    assertEquals(ReducerPlan.hash(0, 2, 2), t[2], "a key expected to carry nothing is hashed");
  }

  @Test
  void balanceIsNearTheMeanAndTheSameEveryTime() {
    SplittableRandom r = new SplittableRandom(11);
    for (int reducers : new int[] {2, 7, 64, 512}) {
      long[] loads = new long[8 * reducers];
      for (int i = 0; i < loads.length; i++) {
        // a skewed spread: a few heavy keys, many light ones
        loads[i] = (long) (1000 * Math.pow(r.nextDouble(), 3)) + 1;
      }
      int[] t = ReducerPlan.balance(loads, 64, reducers);
      assertArrayEquals(t, ReducerPlan.balance(loads.clone(), 64, reducers), "deterministic");
      long[] sums = new long[reducers];
      long total = 0;
      long heaviest = 0;
      for (int i = 0; i < loads.length; i++) {
        sums[t[i]] += loads[i];
        total += loads[i];
        heaviest = Math.max(heaviest, loads[i]);
      }
      long max = java.util.Arrays.stream(sums).max().orElseThrow();
      // longest processing time first: the largest is at most the mean plus the heaviest key
      assertTrue(max <= (double) total / reducers + heaviest, reducers + " reducers: largest " + max);
    }
  }

  @Test
  void theTableSurvivesTheConfiguration() {
    SplittableRandom r = new SplittableRandom(12);
    for (int reducers : new int[] {2, 3, 7, 128, 1000}) {
      long[] loads = new long[3 * 37];
      for (int i = 0; i < loads.length; i++) {
        loads[i] = r.nextInt(5000);
      }
      int[] t = ReducerPlan.balance(loads, 37, reducers);
      Configuration c = new Configuration(false);
      ReducerPlan p = planOf(t, reducers, 3, 37);
      c.set(JobKeys.REDUCER_PLAN.key(), p.encode());
      TilePartitioner part = new TilePartitioner();
      part.setConf(c);
      for (int f = 0; f < 3; f++) {
        for (int tile = 0; tile < 37; tile++) {
          assertEquals(t[f * 37 + tile], part.getPartition(new SubImageKey(f, tile, r.nextInt()), null, reducers),
              reducers + " reducers, frame " + f + " tile " + tile);
        }
      }
      assertEquals(ReducerPlan.hash(3, 5, reducers), part.getPartition(new SubImageKey(3, 5, 0), null, reducers),
          "a frame beyond the table is hashed");
      assertEquals(ReducerPlan.hash(1, 5, reducers + 1), part.getPartition(new SubImageKey(1, 5, 0), null, reducers + 1),
          "another reducer count than the plan's: hashed");
    }
  }

  @Test
  void aMalformedPlanNamesTheKey() {
    for (String bad : new String[] {"2;8", "1;0", "1;4;2;3;AAAA", "1;x", "1;4;1;2"}) {
      IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> ReducerPlan.decode(bad), bad);
      assertTrue(e.getMessage().startsWith(JobKeys.REDUCER_PLAN.key()), e.getMessage());
    }
    // reducer 3 of 3 (two bits: 11) cannot be
    IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> ReducerPlan.decode("1;3;1;1;wA"));
    assertTrue(e.getMessage().contains("reducer 3 of 3"), e.getMessage());
  }

  @Test
  void aJobsPlanWeighsItsTilesAndLargeJobsAreHashed() {
    VolumeMeta meta = TestMetas.of(new int[] {64, 64, 64}, new int[] {16, 16, 16}, new double[] {1, 1, 1});
    SceneSpec s = new SceneSpec();
    s.projection = "dvr";
    s.view = "30,20";
    s.width = 128;
    s.height = 128;
    Scene scene = s.build();
    ReducerPlan p = ReducerPlan.forJob(scene, meta, 16, 8, false);
    assertTrue(p.balanced());
    assertEquals(p.encode(), ReducerPlan.forJob(scene, meta, 16, 8, false).encode(), "the same plan every time");
    assertEquals(p.encode(), ReducerPlan.decode(p.encode()).encode());
    assertFalse(ReducerPlan.forJob(scene, meta, 16, 1, false).balanced(), "one reducer: nothing to plan");
    // 2^21 keys of 10 bits: more than the table may take
    s.width = 4096;
    s.height = 4096;
    s.frames = 8;
    s.orbit = 90;
    assertFalse(ReducerPlan.forJob(s.build(), meta, 8, 1000, false).balanced(), "too many keys for a table: hashed");
  }

  @Test
  void hashedKeysSpreadOverEveryReducer() {
    for (int reducers : new int[] {2, 3, 7, 16, 61}) {
      int[] count = new int[reducers];
      for (int t = 0; t < 16 * reducers; t++) {
        count[ReducerPlan.hash(5, t, reducers)]++;
      }
      for (int r = 0; r < reducers; r++) {
        assertTrue(count[r] >= 4 && count[r] <= 40, reducers + " reducers: reducer " + r + " got " + count[r] + " of "
            + 16 * reducers + " consecutive tiles");
      }
    }
  }

  /** A plan of {@code table}, through its encoding (as the job hands it to the tasks). */
  static ReducerPlan planOf(int[] table, int reducers, int frames, int tiles) {
    return ReducerPlan.decode(new ReducerPlan(reducers, frames, tiles, table).encode());
  }
}
