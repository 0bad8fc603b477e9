package org.volmr;

import static com.tngtech.archunit.lang.syntax.ArchRuleDefinition.noClasses;
import static com.tngtech.archunit.library.Architectures.layeredArchitecture;
import static com.tngtech.archunit.library.dependencies.SlicesRuleDefinition.slices;
import static org.junit.jupiter.api.Assertions.assertTrue;

import com.tngtech.archunit.core.domain.JavaClasses;
import com.tngtech.archunit.core.importer.ClassFileImporter;
import com.tngtech.archunit.core.importer.ImportOption;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;

/**
 * The package structure of docs/design.md, enforced on the main classes: no package cycle; the
 * render core, the scene and the volume model free of Hadoop, JOCL and the layers above them;
 * JOCL only in cl; nothing depends on cli; and each layer reaches only the layers below it:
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
}
