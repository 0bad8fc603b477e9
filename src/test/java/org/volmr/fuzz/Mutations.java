package org.volmr.fuzz;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.node.ArrayNode;
import com.fasterxml.jackson.databind.node.ObjectNode;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Random;

/** The fuzzer's mutations of bytes, NRRD header lines and JSON documents, each saying what it did. */
final class Mutations {
  static final String[] EXTREMES = {"0", "-1", "1", "-0", "1e308", "-1e308", "1e-320", "NaN", "Infinity", "-Infinity",
      "2147483647", "2147483648", "-2147483649", "4294967296", "9223372036854775808", "65536", "99999999999", "0.5",
      "1e5", "3", "1e-9", "0.001", "4097"};
  static final ObjectMapper JSON = new ObjectMapper();

  private Mutations() {}

  /** One mutation: the bytes, what was done, and whether it only replaced bytes in place in [from, to). */
  static final class Mutation {
    byte[] bytes;
    String what;
    int from = -1;
    int to = -1;
    boolean inPlace;
  }

  static Mutation mutateBytes(Random r, byte[] in, int focusFrom, int focusTo) {
    Mutation m = new Mutation();
    byte[] b = in.clone();
    int span = Math.max(1, focusTo - focusFrom);
    int at = focusFrom + r.nextInt(span);
    switch (r.nextInt(7)) {
      case 0 -> {
        int bit = r.nextInt(8);
        b[at] ^= (byte) (1 << bit);
        m.what = "flip bit " + bit + " at " + at;
        m.inPlace = true;
        m.from = at;
        m.to = at + 1;
      }
      case 1 -> {
        int n = 1 + r.nextInt(4);
        for (int i = 0; i < n && at + i < b.length; i++) {
          b[at + i] = (byte) (r.nextBoolean() ? r.nextInt(256) : (r.nextBoolean() ? 0xff : 0));
        }
        m.what = "set " + n + " bytes at " + at;
        m.inPlace = true;
        m.from = at;
        m.to = Math.min(b.length, at + n);
      }
      case 2 -> {
        b = Arrays.copyOf(b, at);
        m.what = "truncate to " + at;
      }
      case 3 -> {
        byte[] ins = new byte[1 + r.nextInt(16)];
        r.nextBytes(ins);
        b = splice(b, at, 0, ins);
        m.what = "insert " + ins.length + " bytes at " + at;
      }
      case 4 -> {
        int n = 1 + r.nextInt(Math.min(64, b.length - at));
        b = splice(b, at, n, new byte[0]);
        m.what = "delete " + n + " bytes at " + at;
      }
      case 5 -> {
        int n = 1 + r.nextInt(Math.min(64, b.length - at));
        b = splice(b, at, 0, Arrays.copyOfRange(b, at, at + n));
        m.what = "duplicate " + n + " bytes at " + at;
      }
      default -> {
        // a 32-bit field overwritten with an extreme value (lengths, dims, counts)
        int[] values = {Integer.MAX_VALUE, Integer.MIN_VALUE, -1, 0, 2_147_483_000, 1 << 30, 65536};
        int v = values[r.nextInt(values.length)];
        int p = Math.min(at, b.length - 4);
        if (p < 0) {
          m.what = "no-op on a short file";
          break;
        }
        ByteBuffer.wrap(b).order(r.nextBoolean() ? ByteOrder.BIG_ENDIAN : ByteOrder.LITTLE_ENDIAN).putInt(p, v);
        m.what = "int " + v + " at " + p;
        m.inPlace = true;
        m.from = p;
        m.to = p + 4;
      }
    }
    m.bytes = b;
    return m;
  }

  static byte[] splice(byte[] b, int at, int remove, byte[] insert) {
    byte[] out = new byte[b.length - remove + insert.length];
    System.arraycopy(b, 0, out, 0, at);
    System.arraycopy(insert, 0, out, at, insert.length);
    System.arraycopy(b, at + remove, out, at + insert.length, b.length - at - remove);
    return out;
  }

  /** A NRRD header edited line by line: a line removed, duplicated, or a field's value made extreme. */
  static Mutation mutateNrrdHeader(Random r, byte[] in, int headerEnd) {
    String head = new String(in, 0, headerEnd, StandardCharsets.ISO_8859_1);
    List<String> lines = new ArrayList<>(Arrays.asList(head.split("\n", -1)));
    // lines: magic, fields..., "", "" (the blank line and the split's tail)
    int i = 1 + r.nextInt(Math.max(1, lines.size() - 3));
    Mutation m = new Mutation();
    switch (r.nextInt(3)) {
      case 0 -> {
        m.what = "remove header line '" + lines.get(i) + "'";
        lines.remove(i);
      }
      case 1 -> {
        m.what = "duplicate header line '" + lines.get(i) + "'";
        lines.add(i, lines.get(i));
      }
      default -> {
        String line = lines.get(i);
        int colon = line.indexOf(':');
        String[] values = line.substring(colon + 1).trim().split(" ");
        values[r.nextInt(values.length)] = EXTREMES[r.nextInt(EXTREMES.length)];
        String edited = line.substring(0, colon + 1) + " " + String.join(" ", values);
        m.what = "header line '" + line + "' -> '" + edited + "'";
        lines.set(i, edited);
      }
    }
    byte[] h = String.join("\n", lines).getBytes(StandardCharsets.ISO_8859_1);
    m.bytes = splice(in, 0, headerEnd, h);
    return m;
  }

  /** A JSON document edited as a tree: a field removed, duplicated, retyped or given an extreme number. */
  static Mutation mutateJson(Random r, byte[] in) throws Exception {
    JsonNode root = JSON.readTree(in);
    List<JsonNode> containers = new ArrayList<>();
    collect(root, containers);
    JsonNode c = containers.get(r.nextInt(containers.size()));
    Mutation m = new Mutation();
    String text;
    if (c instanceof ObjectNode o && o.size() > 0) {
      List<String> names = new ArrayList<>();
      o.fieldNames().forEachRemaining(names::add);
      String f = names.get(r.nextInt(names.size()));
      switch (r.nextInt(4)) {
        case 0 -> {
          o.remove(f);
          m.what = "remove field '" + f + "'";
          text = root.toString();
        }
        case 1 -> {
          // a duplicate key cannot live in a tree: write it into the text
          String s = root.toString();
          String key = "\"" + f + "\":";
          int at = s.indexOf(key);
          String dup = key + o.get(f).toString() + ",";
          text = at < 0 ? s : s.substring(0, at) + dup + s.substring(at);
          m.what = "duplicate field '" + f + "'";
        }
        case 2 -> {
          JsonNode[] kinds = {JSON.nullNode(), JSON.getNodeFactory().textNode("x"), JSON.createArrayNode(),
              JSON.createObjectNode(), JSON.getNodeFactory().booleanNode(true)};
          JsonNode v = kinds[r.nextInt(kinds.length)];
          o.set(f, v);
          m.what = "field '" + f + "' = " + v;
          text = root.toString();
        }
        default -> {
          String v = EXTREMES[r.nextInt(EXTREMES.length)];
          m.what = "field '" + f + "' = " + v;
          text = setRaw(root, o, f, v);
        }
      }
    } else {
      ArrayNode a = (ArrayNode) c;
      int i = a.size() == 0 ? 0 : r.nextInt(a.size());
      switch (r.nextInt(3)) {
        case 0 -> {
          if (a.size() > 0) {
            a.remove(i);
          }
          m.what = "remove element " + i;
          text = root.toString();
        }
        case 1 -> {
          if (a.size() > 0) {
            a.insert(i, a.get(i).deepCopy());
          }
          m.what = "duplicate element " + i;
          text = root.toString();
        }
        default -> {
          String v = EXTREMES[r.nextInt(EXTREMES.length)];
          if (a.size() > 0) {
            a.set(i, JSON.getNodeFactory().textNode("\u0000" + v));
          }
          m.what = "element " + i + " = " + v;
          text = root.toString().replace("\"\\u0000" + v + "\"", v);
        }
      }
    }
    m.bytes = text.getBytes(StandardCharsets.UTF_8);
    return m;
  }

  /** A numeric field anywhere in the document (step, zoom, sizes, opacities, offsets...) set to an extreme number. */
  static Mutation extremeNumber(Random r, byte[] in) throws Exception {
    JsonNode root = JSON.readTree(in);
    List<JsonNode> containers = new ArrayList<>();
    collect(root, containers);
    List<Object[]> numeric = new ArrayList<>();
    for (JsonNode c : containers) {
      if (c instanceof ObjectNode o) {
        o.fields().forEachRemaining(e -> {
          if (e.getValue().isNumber()) {
            numeric.add(new Object[] {o, e.getKey()});
          }
        });
      }
    }
    Object[] pick = numeric.get(r.nextInt(numeric.size()));
    String v = EXTREMES[r.nextInt(EXTREMES.length)];
    Mutation m = new Mutation();
    m.what = "number '" + pick[1] + "' = " + v;
    m.bytes = setRaw(root, (ObjectNode) pick[0], (String) pick[1], v).getBytes(StandardCharsets.UTF_8);
    return m;
  }

  /** The document with {@code o.f} set to the raw JSON token {@code v} (NaN and Infinity as Jackson writes them unquoted). */
  static String setRaw(JsonNode root, ObjectNode o, String f, String v) {
    o.put(f, "\u0000" + v);
    return root.toString().replace("\"\\u0000" + v + "\"", v);
  }

  static void collect(JsonNode n, List<JsonNode> out) {
    if (n.isContainerNode()) {
      out.add(n);
      for (JsonNode c : n) {
        collect(c, out);
      }
    }
  }

}
