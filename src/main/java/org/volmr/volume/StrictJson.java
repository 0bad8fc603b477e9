package org.volmr.volume;

import com.fasterxml.jackson.core.StreamReadFeature;
import com.fasterxml.jackson.databind.DeserializationFeature;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.json.JsonMapper;

/**
 * The one JSON reading policy for VolMR's files (volume.json, scene files, transfer functions,
 * keyframes): trailing tokens after the value and duplicate keys are errors, and so are unknown
 * fields unless the format reserves room for them. Jackson's stream limits apply (strings up to 20
 * million characters, numbers up to 1000 digits, nesting 1000 deep).
 */
public final class StrictJson {
  private StrictJson() {}

  /** A mapper that refuses trailing tokens and duplicate keys, and unknown fields when {@code refuseUnknownFields}. */
  public static ObjectMapper mapper(boolean refuseUnknownFields) {
    return JsonMapper.builder()
        .enable(DeserializationFeature.FAIL_ON_TRAILING_TOKENS)
        .enable(StreamReadFeature.STRICT_DUPLICATE_DETECTION)
        .configure(DeserializationFeature.FAIL_ON_UNKNOWN_PROPERTIES, refuseUnknownFields)
        .build();
  }
}
