package org.volmr.cli;

import java.util.List;
import java.util.concurrent.Callable;
import org.volmr.scene.TransferPresets;
import picocli.CommandLine.Command;

/** {@code volmr presets}: lists the built-in transfer functions {@code --tf NAME} takes. */
@Command(name = "presets", mixinStandardHelpOptions = true,
    description = "List the built-in transfer-function presets that --tf NAME takes: a header, then one a line: "
        + "name, units, whether it shades (lights samples; --shade/--no-shade override it), source, description.")
final class PresetsCommand implements Callable<Integer> {
  /** The column headings. */
  static final List<String> HEADER = List.of("name", "units", "shade", "source", "description");

  @Override
  public Integer call() {
    int name = HEADER.get(0).length();
    int units = HEADER.get(1).length();
    int source = HEADER.get(3).length();
    for (TransferPresets.Preset p : TransferPresets.all()) {
      name = Math.max(name, p.name.length());
      units = Math.max(units, p.units.length());
      source = Math.max(source, p.source.length());
    }
    String row = "%-" + name + "s  %-" + units + "s  %-5s  %-" + source + "s  %s%n";
    System.out.printf(java.util.Locale.ROOT, row, HEADER.toArray());
    for (TransferPresets.Preset p : TransferPresets.all()) {
      System.out.printf(java.util.Locale.ROOT, row, p.name, p.units, TransferPresets.shades(p.name) ? "yes" : "no",
          p.source, p.description);
    }
    return 0;
  }
}
