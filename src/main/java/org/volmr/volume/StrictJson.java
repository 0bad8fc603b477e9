package org.volmr.volume;

import com.fasterxml.jackson.core.StreamReadFeature;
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
}
