package org.volmr.config;

/**
 * A class whose {@code public static final ConfigKey} fields are the keys one layer owns. Each
 * holder is listed in {@code META-INF/services/org.volmr.config.KeyHolder} and found through
 * {@link java.util.ServiceLoader}, so this package, which every layer uses, names none of them;
 * {@link ConfigKey#all()} and the configuration page list the holders in that file's order. A
 * holder has a public no-argument constructor for the loader; a new layer's key class implements
 * this interface and adds its name to that file (ArchitectureTest fails when one does not).
 */
public interface KeyHolder {}
