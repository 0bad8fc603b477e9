package org.volmr.config;

/** VolMR's name and version, as {@code volmr --version} prints it and PNG files name their software. */
public final class Version {
  private Version() {}

  /** The version number. */
  public static final String NUMBER = "0.1.0";
  /** Name and version: {@code VolMR 0.1.0}. */
  public static final String NAME = "VolMR " + NUMBER;
}
