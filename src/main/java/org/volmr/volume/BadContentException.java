package org.volmr.volume;

/**
 * A file that reads back whole but whose content VolMR refuses: a header field (type, sizes,
 * spacing, encoding, magic), a NRRD {@code data file} field. The file has to be edited or written
 * again, so it counts as a bad parameter (exit 2, see docs/usage.md, "Exit codes"); voxel data that
 * is truncated or corrupt stays a {@link VolumeFormatException} (bad data, exit 1).
 */
public class BadContentException extends VolumeFormatException {
  private static final long serialVersionUID = 1L;

  public BadContentException(String file, String fault) {
    super(file, fault);
  }
}
