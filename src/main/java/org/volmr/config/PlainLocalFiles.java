package org.volmr.config;

/**
 * Marks a raw local file system of VolMR's own that reads and writes files exactly as Hadoop's raw local file system
 * does (it differs in nothing the writers see), so that the image writers, which write the plain local file system's
 * files directly, treat it as that one (here, below the layers, because the writers and the file system live in two
 * layers that do not know each other).
 */
public interface PlainLocalFiles {
}
