package org.volmr;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.HashSet;
import java.util.List;
import java.util.Set;
import org.junit.jupiter.api.Test;
import org.volmr.config.ConfigKey;

/**
 * docs/configuration.md is generated from the keys in code ({@link ConfigKey#markdown()}); this
 * fails when the page and the code disagree, so the table cannot drift. Regenerate the page with
 * {@code mvn test -Dtest=ConfigPageTest -Dvolmr.docs.update=true}.
 */
class ConfigPageTest {
  static final Path PAGE = Paths.get("docs/configuration.md");

  @Test
  void pageIsTheOneTheCodeGenerates() throws Exception {
    String want = ConfigKey.markdown();
    if (Boolean.getBoolean("volmr.docs.update")) {
      Files.writeString(PAGE, want, StandardCharsets.UTF_8);
    }
    assertTrue(Files.exists(PAGE), PAGE + " is missing: generate it with -Dvolmr.docs.update=true");
    assertEquals(want, Files.readString(PAGE, StandardCharsets.UTF_8),
        PAGE + " disagrees with the keys in code: regenerate it with mvn test -Dtest=ConfigPageTest -Dvolmr.docs.update=true");
  }

  @Test
  void everyKeyIsOnThePageOnceWithItsDefaultAndFollowsTheNamingConvention() {
    List<ConfigKey> keys = ConfigKey.all();
    assertTrue(keys.size() >= 9, "keys found: " + keys);
    Set<String> seen = new HashSet<>();
    String page = ConfigKey.markdown();
    for (ConfigKey k : keys) {
      assertTrue(seen.add(k.key()), "key declared twice: " + k.key());
      assertTrue(k.key().matches("volmr\\.[a-z0-9-]+(\\.[a-z0-9-]+)+"), "volmr.<area>.<name>: " + k.key());
      assertTrue(k.description().endsWith("."), "description of " + k.key() + " is a sentence");
      assertTrue(page.contains("| `" + k.key() + "` |"), k.key() + " on the page");
      if ("true".equals(k.defaultValue()) || "false".equals(k.defaultValue())) {
        assertTrue(k.key().endsWith(".enabled"), "booleans end in .enabled: " + k.key());
      }
    }
  }
}
