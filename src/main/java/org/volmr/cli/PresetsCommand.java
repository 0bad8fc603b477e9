package org.volmr.cli;

import java.util.concurrent.Callable;
import org.volmr.scene.TransferPresets;
import picocli.CommandLine.Command;

/** {@code volmr presets}: lists the built-in transfer functions {@code --tf NAME} takes. */
@Command(name = "presets", mixinStandardHelpOptions = true,
    description = "List the built-in transfer-function presets that --tf NAME takes, one a line: name, units, description.")
final class PresetsCommand implements Callable<Integer> {
  @Override
  public Integer call() {
    int width = 0;
    for (TransferPresets.Preset p : TransferPresets.all()) {
      width = Math.max(width, p.name.length());
    }
    for (TransferPresets.Preset p : TransferPresets.all()) {
      System.out.printf(java.util.Locale.ROOT, "%-" + width + "s  %-10s  %s%n", p.name, p.units, p.description);
    }
    return 0;
  }
}
