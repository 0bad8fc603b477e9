package org.volmr.volume;

import com.fasterxml.jackson.core.JacksonException;
import com.fasterxml.jackson.core.JsonLocation;
import com.fasterxml.jackson.core.JsonParser;
import com.fasterxml.jackson.core.JsonStreamContext;
import com.fasterxml.jackson.core.JsonToken;
import com.fasterxml.jackson.core.StreamReadFeature;
import com.fasterxml.jackson.core.exc.StreamConstraintsException;
import com.fasterxml.jackson.databind.JsonMappingException;
import com.fasterxml.jackson.databind.exc.MismatchedInputException;
import com.fasterxml.jackson.databind.exc.UnrecognizedPropertyException;
import com.fasterxml.jackson.databind.DeserializationFeature;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.json.JsonMapper;

/**
 * The one JSON reading policy for VolMR's files (volume.json, scene files, transfer functions,
 * keyframes): trailing tokens after the value and duplicate keys are errors, and so are unknown
 * fields unless the format reserves room for them. Jackson's stream limits apply (strings up to 20
 * million characters, numbers up to 1000 digits, nesting 1000 deep), and no file may be larger
 * than {@link #MAX_FILE_BYTES}: {@link #readFile} refuses a larger one before parsing anything.
 */
public final class StrictJson {
  /** The largest scene, transfer-function or keyframe file VolMR reads: 16 MiB. */
  public static final int MAX_FILE_BYTES = 16 << 20;
  /**
   * The largest volume.json VolMR reads: 256 MiB (about 300 bytes a brick: some 800,000 bricks, a
   * 4096^3 volume in bricks of 48).
   */
  public static final int MAX_VOLUME_JSON_BYTES = 256 << 20;

  private StrictJson() {}

  /**
   * The bytes of a scene, transfer-function or keyframe file, read to its end: at most
   * {@link #MAX_FILE_BYTES}, or a {@link VolumeFormatException} naming {@code name} before
   * anything is parsed.
   */
  public static byte[] readFile(java.io.InputStream in, String name) throws java.io.IOException {
    return readFile(in, name, MAX_FILE_BYTES);
  }

  /** As {@link #readFile(java.io.InputStream, String)} with a limit of {@code maxBytes}. */
  public static byte[] readFile(java.io.InputStream in, String name, int maxBytes) throws java.io.IOException {
    byte[] b = in.readNBytes(maxBytes + 1);
    if (b.length > maxBytes) {
      throw new VolumeFormatException(name, "is larger than " + (maxBytes >> 20) + " MiB, the limit for this JSON file");
    }
    return b;
  }

  /** A mapper that refuses trailing tokens and duplicate keys, and unknown fields when {@code refuseUnknownFields}. */
  public static ObjectMapper mapper(boolean refuseUnknownFields) {
    return JsonMapper.builder()
        .enable(DeserializationFeature.FAIL_ON_TRAILING_TOKENS)
        .enable(StreamReadFeature.STRICT_DUPLICATE_DETECTION)
        .configure(DeserializationFeature.FAIL_ON_UNKNOWN_PROPERTIES, refuseUnknownFields)
        .build();
  }

  /**
   * A value a reader refuses, in plain words (e.g. {@code 12.7 is not an integer}); {@link #describe}
   * prefixes the line, column and field. {@code element} is the index within an array of numbers,
   * or -1.
   */
  public static final class BadValue extends MismatchedInputException {
    private static final long serialVersionUID = 1L;
    private final int element;

    public BadValue(JsonParser p, int element, String message) {
      super(p, message, (Class<?>) null);
      this.element = element;
    }
  }

  /**
   * What is wrong with a JSON file, in plain words and without the reader's own names: {@code line
   * L, column C: } where it is known, the field (as {@code field 'sweep.from[1]': }) where it is
   * known, then the fault, such as {@code expected an integer, found a string}, {@code 12.7 is not
   * an integer}, {@code the file ends before the JSON value is complete}.
   */
  public static String describe(JacksonException e) {
    StringBuilder s = new StringBuilder();
    JsonLocation l = e.getLocation();
    if (l != null && l.getLineNr() > 0) {
      s.append("line ").append(l.getLineNr()).append(", column ").append(l.getColumnNr()).append(": ");
    }
    String field = e instanceof JsonMappingException ? path((JsonMappingException) e) : "";
    JsonParser parser = e.getProcessor() instanceof JsonParser ? (JsonParser) e.getProcessor() : null;
    if (field.isEmpty() && parser != null && !(e instanceof JsonMappingException)) {
      field = path(parser.getParsingContext());
    }
    if (e instanceof BadValue && ((BadValue) e).element >= 0) {
      field += "[" + ((BadValue) e).element + "]";
    }
    if (e instanceof UnrecognizedPropertyException) {
      UnrecognizedPropertyException u = (UnrecognizedPropertyException) e;
      java.util.List<String> known = new java.util.ArrayList<>();
      u.getKnownPropertyIds().forEach(k -> known.add(String.valueOf(k)));
      java.util.Collections.sort(known);
      return s.append("unknown field '").append(field).append("' (known here: ").append(String.join(", ", known))
          .append(')').toString();
    }
    String message = e.getOriginalMessage() == null ? "" : e.getOriginalMessage();
    java.util.regex.Matcher twice = java.util.regex.Pattern.compile("^Duplicate field '(.*)'$").matcher(message);
    if (twice.matches()) {
      return s.append("field '").append(field.isEmpty() ? twice.group(1) : field).append("' is given twice").toString();
    }
    if (message.startsWith("No content to map")) {
      return "the file is empty, where a JSON value is expected";
    }
    if (message.startsWith("Unexpected end-of-input")) {
      return s.append("the file ends before the JSON value is complete").toString();
    }
    if (!field.isEmpty()) {
      s.append("field '").append(field).append("': ");
    }
    if (e instanceof BadValue) {
      return s.append(message).toString();
    }
    if (e instanceof MismatchedInputException) {
      if (message.startsWith("Trailing token")) {
        return s.append("more follows the end of the JSON value, where a file holds one value").toString();
      }
      Class<?> t = ((MismatchedInputException) e).getTargetType();
      return s.append("expected ").append(t == null ? "another value" : expected(t)).append(", found ")
          .append(found(parser == null ? null : parser.currentToken())).toString();
    }
    if (e instanceof StreamConstraintsException) {
      return s.append("beyond the reader's limits (numbers up to 1000 digits, strings up to 20 million characters, "
          + "nesting up to 1000 deep)").toString();
    }
    if (message.contains("ALLOW_NON_NUMERIC_NUMBERS")) {
      return s.append("NaN and Infinity are not JSON numbers: give a finite number").toString();
    }
    if (message.contains("ALLOW_COMMENTS")) {
      return s.append("comments are not JSON").toString();
    }
    String plain = message.replaceAll(":? ?enable `[^`]*` to allow", "").replaceAll(" \\(code -?[0-9]+\\)", "")
        .replaceAll(" ?\\(start marker at .*", "");
    if (plain.contains("`") || plain.contains("Feature") || plain.contains("com.fasterxml") || plain.isBlank()) {
      plain = "malformed JSON";
    }
    return s.append(plain).toString();
  }

  /** The field a mapping fault is in, as {@code a.b[2].c}. */
  private static String path(JsonMappingException e) {
    StringBuilder path = new StringBuilder();
    for (JsonMappingException.Reference r : e.getPath()) {
      if (r.getFieldName() != null) {
        path.append(path.length() == 0 ? "" : ".").append(r.getFieldName());
      } else if (r.getIndex() >= 0) {
        path.append('[').append(r.getIndex()).append(']');
      }
    }
    return path.toString();
  }

  /** The field a parser is in, as {@code a.b[2].c}. */
  private static String path(JsonStreamContext c) {
    String path = "";
    for (; c != null && !c.inRoot(); c = c.getParent()) {
      if (c.inArray()) {
        path = "[" + Math.max(0, c.getCurrentIndex()) + "]" + path;
      } else if (c.getCurrentName() != null) {
        path = (c.getParent() != null && !c.getParent().inRoot() ? "." : "") + c.getCurrentName() + path;
      }
    }
    return path;
  }

  /** What a value of type {@code t} is, in words. */
  private static String expected(Class<?> c) {
    if (c == int.class || c == Integer.class || c == long.class || c == Long.class) {
      return "an integer";
    }
    if (c == double.class || c == Double.class || c == float.class || c == Float.class) {
      return "a number";
    }
    if (c == boolean.class || c == Boolean.class) {
      return "true or false";
    }
    if (c == String.class) {
      return "a string";
    }
    return c.isArray() || java.util.Collection.class.isAssignableFrom(c) ? "an array" : "an object";
  }

  /** What a token is, in words. */
  public static String found(JsonToken t) {
    if (t == null) {
      return "nothing";
    }
    switch (t) {
      case VALUE_STRING: return "a string";
      case VALUE_NUMBER_INT: return "an integer";
      case VALUE_NUMBER_FLOAT: return "a number";
      case VALUE_TRUE: return "true";
      case VALUE_FALSE: return "false";
      case VALUE_NULL: return "null";
      case START_ARRAY: return "an array";
      case START_OBJECT: return "an object";
      default: return "the end of an object or array";
    }
  }
}
