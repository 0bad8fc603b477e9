package org.volmr;

import static com.tngtech.archunit.lang.syntax.ArchRuleDefinition.noClasses;
import static com.tngtech.archunit.library.Architectures.layeredArchitecture;
import static com.tngtech.archunit.library.dependencies.SlicesRuleDefinition.slices;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.tngtech.archunit.core.domain.JavaClass;
import com.tngtech.archunit.core.domain.JavaClasses;
import com.tngtech.archunit.core.domain.JavaModifier;
import com.tngtech.archunit.core.importer.ClassFileImporter;
import com.tngtech.archunit.core.importer.ImportOption;
import java.io.InputStream;
import java.nio.charset.StandardCharsets;
import java.util.Set;
import java.util.TreeSet;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.volmr.config.ConfigKey;

/**
 * The package structure of docs/design.md, enforced on the main classes: no package cycle; the
 * render core, the scene and the volume model free of Hadoop, JOCL and the layers above them;
 * JOCL only in cl; nothing depends on cli; config names no other package even in a string (which
 * the rules on dependencies cannot see); and each layer reaches only the layers below it:
 *
 * <pre>
 * config <- volume <- scene <- render <- cl
 *                  store (volume, Hadoop)      image (render)
 *        mapreduce, local (render, cl, store, image) <- tradeoff (local), bench (local, mapreduce) <- cli
 * </pre>
 */
class ArchitectureTest {
  static JavaClasses classes;

  @BeforeAll
  static void importMainClasses() {
    classes = new ClassFileImporter().withImportOption(ImportOption.Predefined.DO_NOT_INCLUDE_TESTS).importPackages("org.volmr");
    // the rules below mean something only if the packages hold classes
    for (String p : new String[] {"config", "volume", "scene", "render", "cl", "store", "image", "mapreduce", "local",
        "tradeoff", "bench", "cli"}) {
      assertTrue(classes.stream().anyMatch(c -> c.getPackageName().equals("org.volmr." + p)), "no classes in org.volmr." + p);
    }
  }

  @Test
  void noPackageCycles() {
    slices().matching("org.volmr.(*)..").should().beFreeOfCycles().check(classes);
  }

  @Test
  void theCoreKnowsNoHadoopNoJoclAndNoLayerAboveIt() {
    noClasses().that().resideInAnyPackage("org.volmr.render..", "org.volmr.scene..", "org.volmr.volume..", "org.volmr.config..")
        .should().dependOnClassesThat().resideInAnyPackage("org.apache.hadoop..", "org.jocl..", "org.volmr.mapreduce..",
            "org.volmr.cl..", "org.volmr.store..", "org.volmr.local..", "org.volmr.image..", "org.volmr.tradeoff..",
            "org.volmr.cli..")
        .because("the render core reaches the device through render.BrickKernel and storage through its callers")
        .check(classes);
  }

  @Test
  void joclOnlyInCl() {
    noClasses().that().resideOutsideOfPackage("org.volmr.cl..").should().dependOnClassesThat().resideInAPackage("org.jocl..")
        .check(classes);
  }

  @Test
  void nothingDependsOnCli() {
    noClasses().that().resideOutsideOfPackage("org.volmr.cli..").should().dependOnClassesThat()
        .resideInAPackage("org.volmr.cli..").check(classes);
  }

  @Test
  void layersReachOnlyTheLayersBelowThem() {
    layeredArchitecture().consideringOnlyDependenciesInLayers()
        .layer("config").definedBy("org.volmr.config..")
        .layer("volume").definedBy("org.volmr.volume..")
        .layer("scene").definedBy("org.volmr.scene..")
        .layer("render").definedBy("org.volmr.render..")
        .layer("cl").definedBy("org.volmr.cl..")
        .layer("store").definedBy("org.volmr.store..")
        .layer("image").definedBy("org.volmr.image..")
        .layer("mapreduce").definedBy("org.volmr.mapreduce..")
        .layer("local").definedBy("org.volmr.local..")
        .layer("tradeoff").definedBy("org.volmr.tradeoff..")
        .layer("bench").definedBy("org.volmr.bench..")
        .layer("cli").definedBy("org.volmr.cli..")
        .whereLayer("cli").mayNotBeAccessedByAnyLayer()
        .whereLayer("tradeoff").mayOnlyBeAccessedByLayers("cli")
        .whereLayer("bench").mayOnlyBeAccessedByLayers("cli")
        .whereLayer("mapreduce").mayOnlyBeAccessedByLayers("bench", "cli")
        .whereLayer("local").mayOnlyBeAccessedByLayers("tradeoff", "bench", "cli")
        .whereLayer("image").mayOnlyBeAccessedByLayers("mapreduce", "local", "tradeoff", "bench", "cli")
        .whereLayer("store").mayOnlyBeAccessedByLayers("mapreduce", "local", "tradeoff", "bench", "cli")
        .whereLayer("cl").mayOnlyBeAccessedByLayers("mapreduce", "local", "tradeoff", "bench", "cli")
        .whereLayer("render").mayOnlyBeAccessedByLayers("cl", "image", "mapreduce", "local", "tradeoff", "bench", "cli")
        .whereLayer("scene").mayOnlyBeAccessedByLayers("render", "cl", "image", "mapreduce", "local", "tradeoff", "bench",
            "cli")
        .check(classes);
  }

  /**
   * Class names in strings (for reflection) are dependencies the rules above cannot see: the
   * constant pool of each config class names no other VolMR package, in dotted or internal form.
   */
  @Test
  void configNamesNoOtherPackageEvenInAString() throws Exception {
    Pattern name = Pattern.compile("org[./]volmr[./]([A-Za-z0-9_]+)");
    int read = 0;
    for (JavaClass c : classes) {
      if (!c.getPackageName().equals("org.volmr.config")) {
        continue;
      }
      String bytes;
      try (InputStream in = c.getSource().orElseThrow().getUri().toURL().openStream()) {
        bytes = new String(in.readAllBytes(), StandardCharsets.ISO_8859_1);
      }
      read++;
      Matcher m = name.matcher(bytes);
      while (m.find()) {
        assertEquals("config", m.group(1), c.getName() + " names " + m.group() + "...");
      }
    }
    assertTrue(read >= 2, "config classes read: " + read);
  }

  /** Every class that declares configuration keys is a holder the lookup finds, so its keys are on the page. */
  @Test
  void everyClassDeclaringKeysIsAHolderTheLookupFinds() {
    Set<String> declaring = new TreeSet<>();
    for (JavaClass c : classes) {
      if (c.getFields().stream().anyMatch(f -> f.getRawType().isEquivalentTo(ConfigKey.class)
          && f.getModifiers().contains(JavaModifier.PUBLIC) && f.getModifiers().contains(JavaModifier.STATIC))) {
        declaring.add(c.getName());
      }
    }
    Set<String> found = new TreeSet<>();
    ConfigKey.holders().forEach(h -> found.add(h.getName()));
    assertTrue(declaring.size() >= 5, "classes declaring keys: " + declaring);
    assertEquals(declaring, found, "classes declaring public static ConfigKeys vs META-INF/services/org.volmr.config.KeyHolder");
  }
}
