package org.volmr.scene;

import com.fasterxml.jackson.core.JacksonException;
import com.fasterxml.jackson.core.JsonParser;
import com.fasterxml.jackson.core.JsonToken;
import com.fasterxml.jackson.databind.DeserializationContext;
import com.fasterxml.jackson.databind.JsonDeserializer;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.module.SimpleModule;
import java.io.IOException;
import java.io.InputStream;
import org.volmr.volume.StrictJson;
import org.volmr.volume.VolumeFormatException;

/**
 * The one place scene, transfer-function and keyframe files (and the scene in a job's
 * configuration) are read: {@link StrictJson}'s policy, and each value of the type its field
 * declares, nothing converted: an integer field takes an integer ({@code 12.7} is refused,
 * {@code 12.0} is 12), a number field a finite number ({@code 1e400} is refused), a string field a
 * string, true/false a boolean; a field that is not optional may not be null. Every fault of the
 * file's content is an {@link IllegalArgumentException} (exit 2) naming the file, the line and
 * column, the field and what is wrong in plain words; a file that cannot be read stays an
 * {@link IOException} (exit 1).
 */
final class SceneJson {
  static final ObjectMapper JSON = StrictJson.mapper(true).registerModule(strictValues());

  private SceneJson() {}

  /** Reads {@code type} from a file of at most {@link StrictJson#MAX_FILE_BYTES}; faults name {@code name}. */
  static <T> T read(InputStream in, String name, Class<T> type) throws IOException {
    return parse(readBytes(in, name), name, type);
  }

  /** The bytes of a file of at most {@link StrictJson#MAX_FILE_BYTES}; faults name {@code name}. */
  static byte[] readBytes(InputStream in, String name) throws IOException {
    try {
      return StrictJson.readFile(in, name);
    } catch (VolumeFormatException e) {
      throw new IllegalArgumentException(e.getMessage(), e);
    }
  }

  /** The names of the top-level fields of JSON bytes that {@link #parse} took as an object. */
  static java.util.List<String> fieldNames(byte[] json) {
    java.util.List<String> names = new java.util.ArrayList<>();
    try {
      JSON.readTree(utf8(json, "")).fieldNames().forEachRemaining(names::add);
    } catch (IOException e) {
      throw new java.io.UncheckedIOException(e); // parsed once already
    }
    return names;
  }

  /**
   * JSON bytes as text: UTF-8, as JSON's standard has it (RFC 8259), decoded strictly, so bytes that
   * are not UTF-8 (or a file the parser would take for UTF-16 or UTF-32) are one line naming the
   * file and the byte, never the decoder's own fault.
   */
  static String utf8(byte[] json, String name) {
    java.nio.charset.CharsetDecoder d = java.nio.charset.StandardCharsets.UTF_8.newDecoder()
        .onMalformedInput(java.nio.charset.CodingErrorAction.REPORT)
        .onUnmappableCharacter(java.nio.charset.CodingErrorAction.REPORT);
    java.nio.ByteBuffer in = java.nio.ByteBuffer.wrap(json);
    try {
      String t = d.decode(in).toString();
      // a byte order mark (EF BB BF), which some editors write, is not part of the JSON
      return t.startsWith("\uFEFF") ? t.substring(1) : t;
    } catch (java.nio.charset.CharacterCodingException e) {
      throw new IllegalArgumentException(name + ": is not UTF-8 text (byte " + in.position() + " starts no UTF-8 character): "
          + "save it as UTF-8 JSON");
    }
  }

  /** Reads {@code type} from JSON bytes (UTF-8, {@link #utf8}); faults name {@code name}. */
  static <T> T parse(byte[] json, String name, Class<T> type) {
    T value;
    String text = utf8(json, name);
    try {
      value = JSON.readValue(text, type);
    } catch (JacksonException e) {
      throw new IllegalArgumentException(name + ": " + StrictJson.describe(e), e);
    } catch (IOException e) {
      throw new java.io.UncheckedIOException(e); // a string cannot fail to read
    }
    if (value == null) {
      throw new IllegalArgumentException(name + ": holds null, expected a JSON " + (type.isArray() ? "array" : "object"));
    }
    return value;
  }

  private static SimpleModule strictValues() {
    SimpleModule m = new SimpleModule("volmr-strict-values");
    m.addDeserializer(int.class, new IntValue(true));
    m.addDeserializer(Integer.class, new IntValue(false));
    m.addDeserializer(double.class, new DoubleValue(true));
    m.addDeserializer(Double.class, new DoubleValue(false));
    m.addDeserializer(double[].class, new DoubleArray());
    m.addDeserializer(boolean.class, new BooleanValue(true));
    m.addDeserializer(Boolean.class, new BooleanValue(false));
    m.addDeserializer(String.class, new StringValue());
    return m;
  }

  private static StrictJson.BadValue bad(JsonParser p, String message) {
    return new StrictJson.BadValue(p, -1, message);
  }

  /** The number at the parser, finite, or a {@link StrictJson.BadValue}. */
  private static double finite(JsonParser p, int element) throws IOException {
    JsonToken t = p.currentToken();
    if (t != JsonToken.VALUE_NUMBER_INT && t != JsonToken.VALUE_NUMBER_FLOAT) {
      throw new StrictJson.BadValue(p, element, "expected a number, found " + StrictJson.found(t));
    }
    double d = p.getDoubleValue();
    if (!Double.isFinite(d)) {
      throw new StrictJson.BadValue(p, element, org.volmr.config.Echo.quote(p.getText())
          + " is beyond the largest number a field holds (about 1.8e308)");
    }
    return d;
  }

  /**
   * A value of a scalar field: a primitive field ({@code int}, {@code double}, {@code boolean}) may not be null,
   * its boxed form may ({@code null} is the field left unset).
   */
  private abstract static class Scalar<T> extends JsonDeserializer<T> {
    private final boolean primitive;
    private final String expected;

    Scalar(boolean primitive, String expected) {
      this.primitive = primitive;
      this.expected = expected;
    }

    @Override
    public T getNullValue(DeserializationContext ctxt) throws StrictJson.BadValue {
      if (primitive) {
        throw bad(ctxt.getParser(), "expected " + expected + ", found null");
      }
      return null;
    }
  }

  /** An integer: a JSON integer within int's range, or a number with no fraction ({@code 12.0}, {@code 1e3}). */
  private static final class IntValue extends Scalar<Integer> {
    IntValue(boolean primitive) {
      super(primitive, "an integer");
    }

    @Override
    public Integer deserialize(JsonParser p, DeserializationContext ctxt) throws IOException {
      JsonToken t = p.currentToken();
      if (t == JsonToken.VALUE_NUMBER_INT && p.getNumberType() == JsonParser.NumberType.INT) {
        return p.getIntValue();
      }
      if (t != JsonToken.VALUE_NUMBER_INT && t != JsonToken.VALUE_NUMBER_FLOAT) {
        throw bad(p, "expected an integer, found " + StrictJson.found(t));
      }
      double d = p.getDoubleValue();
      if (d != Math.rint(d)) {
        throw bad(p, org.volmr.config.Echo.quote(p.getText()) + " is not an integer");
      }
      if (!(Math.abs(d) <= Integer.MAX_VALUE)) {
        throw bad(p, org.volmr.config.Echo.quote(p.getText()) + " is beyond the integers a field holds ("
            + Integer.MIN_VALUE + " to " + Integer.MAX_VALUE + ")");
      }
      return (int) d;
    }
  }

  /** A finite number. */
  private static final class DoubleValue extends Scalar<Double> {
    DoubleValue(boolean primitive) {
      super(primitive, "a number");
    }

    @Override
    public Double deserialize(JsonParser p, DeserializationContext ctxt) throws IOException {
      return finite(p, -1);
    }
  }

  /** An array of finite numbers (null is no array). */
  private static final class DoubleArray extends JsonDeserializer<double[]> {
    @Override
    public double[] deserialize(JsonParser p, DeserializationContext ctxt) throws IOException {
      if (p.currentToken() != JsonToken.START_ARRAY) {
        throw bad(p, "expected an array of numbers, found " + StrictJson.found(p.currentToken()));
      }
      double[] out = new double[4];
      int n = 0;
      while (p.nextToken() != JsonToken.END_ARRAY) {
        if (n == out.length) {
          out = java.util.Arrays.copyOf(out, 2 * n);
        }
        out[n] = finite(p, n);
        n++;
      }
      return java.util.Arrays.copyOf(out, n);
    }
  }

  /** true or false. */
  private static final class BooleanValue extends Scalar<Boolean> {
    BooleanValue(boolean primitive) {
      super(primitive, "true or false");
    }

    @Override
    public Boolean deserialize(JsonParser p, DeserializationContext ctxt) throws IOException {
      JsonToken t = p.currentToken();
      if (t != JsonToken.VALUE_TRUE && t != JsonToken.VALUE_FALSE) {
        throw bad(p, "expected true or false, found " + StrictJson.found(t));
      }
      return t == JsonToken.VALUE_TRUE;
    }
  }

  /** A string (null is none). */
  private static final class StringValue extends JsonDeserializer<String> {
    @Override
    public String deserialize(JsonParser p, DeserializationContext ctxt) throws IOException {
      if (p.currentToken() != JsonToken.VALUE_STRING) {
        throw bad(p, "expected a string, found " + StrictJson.found(p.currentToken()));
      }
      return p.getText();
    }
  }
}
