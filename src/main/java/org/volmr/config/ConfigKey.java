package org.volmr.config;

import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import java.util.ArrayList;
import java.util.List;
import java.util.ServiceLoader;

/**
 * One configuration key VolMR reads: its name, default and description, and typed, checked
 * getters over a plain {@link Lookup} (a Hadoop {@code Configuration} is one through
 * {@code conf::get}). Each layer declares the keys it owns as constants of its own holder class
 * (a {@link KeyHolder}, found through a ServiceLoader, so that this package names no layer above
 * it); {@code docs/configuration.md} is generated from them, and a test fails when the page and
 * the code disagree.
 */
public final class ConfigKey {
  /** Reads a key's raw value: null when the key is not set. */
  @FunctionalInterface
  public interface Lookup {
    String get(String key);
  }

  private final String key;
  private final String defaultValue;
  private final String description;
  private final boolean internal;

  private ConfigKey(String key, String defaultValue, String description, boolean internal) {
    this.key = key;
    this.defaultValue = defaultValue;
    this.description = description;
    this.internal = internal;
  }

  /** A key users set. */
  public static ConfigKey of(String key, String defaultValue, String description) {
    return new ConfigKey(key, defaultValue, description, false);
  }

  /** A key VolMR sets itself (the render command for its tasks). */
  public static ConfigKey internal(String key, String description) {
    return new ConfigKey(key, "", description, true);
  }

  public String key() {
    return key;
  }

  public String defaultValue() {
    return defaultValue;
  }

  public String description() {
    return description;
  }

  public boolean isInternal() {
    return internal;
  }

  public String get(Lookup conf) {
    String v = conf.get(key);
    return v == null ? defaultValue : v;
  }

  public int getInt(Lookup conf) {
    String v = get(conf).trim();
    try {
      return Integer.parseInt(v);
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException(key + " must be an integer, got " + Echo.quote(v));
    }
  }

  /** An integer in [lo, hi], checked. */
  public int getInt(Lookup conf, int lo, int hi) {
    int v = getInt(conf);
    if (v < lo || v > hi) {
      throw new IllegalArgumentException(key + " must lie in " + lo + ".." + hi + ", got " + v);
    }
    return v;
  }

  /** A long integer in [lo, hi], checked. */
  public long getLong(Lookup conf, long lo, long hi) {
    String v = get(conf).trim();
    long n;
    try {
      n = Long.parseLong(v);
    } catch (NumberFormatException e) {
      throw new IllegalArgumentException(key + " must be an integer, got " + Echo.quote(v));
    }
    if (n < lo || n > hi) {
      throw new IllegalArgumentException(key + " must lie in " + lo + ".." + hi + ", got " + n);
    }
    return n;
  }

  public boolean getBoolean(Lookup conf) {
    String v = get(conf).trim();
    if (!"true".equalsIgnoreCase(v) && !"false".equalsIgnoreCase(v)) {
      throw new IllegalArgumentException(key + " must be true or false, got " + Echo.quote(v));
    }
    return Boolean.parseBoolean(v);
  }

  /**
   * The value of a key that takes auto, true or false (any case, trimmed): null for auto; otherwise one line naming the
   * key and the value given.
   */
  public Boolean getAutoBoolean(Lookup conf) {
    String raw = get(conf);
    switch (raw.trim().toLowerCase(java.util.Locale.ROOT)) {
      case "auto":
        return null;
      case "true":
        return Boolean.TRUE;
      case "false":
        return Boolean.FALSE;
      default:
        throw new IllegalArgumentException(key + " must be auto, true or false, got '" + raw + "'");
    }
  }

  @Override
  public String toString() {
    return key;
  }

  /** The classes whose {@code public static final ConfigKey} fields are every key, in the order the page lists them. */
  public static List<Class<? extends KeyHolder>> holders() {
    List<Class<? extends KeyHolder>> out = new ArrayList<>();
    for (ServiceLoader.Provider<KeyHolder> p : ServiceLoader.load(KeyHolder.class, ConfigKey.class.getClassLoader())
        .stream().toList()) {
      out.add(p.type());
    }
    return out;
  }

  /** Every key of every holder, in {@link #holders()} order and declaration order within each. */
  public static List<ConfigKey> all() {
    List<ConfigKey> out = new ArrayList<>();
    for (Class<?> holder : holders()) {
      out.addAll(keysOf(holder));
    }
    return out;
  }

  /** The keys one holder class declares. */
  static List<ConfigKey> keysOf(Class<?> holder) {
    List<ConfigKey> out = new ArrayList<>();
    try {
      for (Field f : holder.getFields()) {
        if (f.getType() == ConfigKey.class && Modifier.isStatic(f.getModifiers())) {
          out.add((ConfigKey) f.get(null));
        }
      }
    } catch (ReflectiveOperationException e) {
      throw new IllegalStateException("configuration key holder " + holder.getName() + " cannot be read", e);
    }
    return out;
  }

  /** The configuration page, {@code docs/configuration.md}, as Markdown. */
  public static String markdown() {
    StringBuilder s = new StringBuilder("# Configuration keys\n\n");
    s.append("Generated from the keys in code (`org.volmr.config.ConfigKey.markdown()`); `ConfigPageTest` fails when this page\n"
        + "and the code disagree. Regenerate it with `mvn test -Dtest=ConfigPageTest -Dvolmr.docs.update=true`.\n\n"
        + "Set keys with Hadoop's generic options before the subcommand's own arguments, e.g.\n"
        + "`scripts/volmr -D volmr.render.tile-size=32 render ...`, or in the job configuration on a cluster.\n"
        + "Keys marked *set by VolMR* are written by the render command for its tasks.\n\n");
    s.append("| key | default | layer | description |\n|---|---|---|---|\n");
    for (Class<?> holder : holders()) {
      String layer = holder.getPackageName().substring(holder.getPackageName().lastIndexOf('.') + 1);
      for (ConfigKey k : keysOf(holder)) {
        String def = k.internal ? "*set by VolMR*" : k.defaultValue.isEmpty() ? "(empty)" : "`" + k.defaultValue + "`";
        s.append("| `").append(k.key).append("` | ").append(def).append(" | ").append(layer).append(" | ")
            .append(k.description).append(" |\n");
      }
    }
    return s.toString();
  }
}
