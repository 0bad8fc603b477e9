package org.volmr.fuzz;

import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.List;
import java.util.Set;
import java.util.regex.Pattern;
import org.volmr.testutil.CliRunner;
import org.volmr.testutil.ErrorForm;

/** What the fuzzer accepts of a case: the form of a refusal, and the images it reads back. */
final class Oracle {
  static final Pattern UNEXPECTED = Pattern.compile("NullPointerException|IndexOutOfBounds|out of bounds for length"
      + "|NegativeArraySize|ClassCastException|ArithmeticException|IllegalStateException|NumberFormatException"
      + "|Cannot invoke|Cannot read|Cannot load|because \"|OutOfMemory|StackOverflow|^java\\.|: java\\.");

  private Oracle() {}

  /** What a case showed: an outcome class (for the summary) or a failure. */
  record Outcome(String kind, String failure) {}

  static float[] pfmPixels(Path out) throws Exception {
    try (var in = Files.newInputStream(out.resolve("frame-00000.pfm"))) {
      return org.volmr.image.PfmReader.read(new java.io.BufferedInputStream(in), "pfm").data;
    }
  }

  /** Exit codes of docs/usage.md's table: 1 bad data, 2 a bad parameter or file content. */
  static final Set<Integer> DATA = Set.of(1);
  static final Set<Integer> CONTENT = Set.of(2);
  static final Set<Integer> EITHER = Set.of(1, 2);

  /**
   * A refusal: {@link ErrorForm#check} (one {@code volmr CMD: error: } line, an exit code of
   * {@code exits}, no library's name, one of {@code names} on the line), and no {@code _SUCCESS}
   * left; the outcome is named by exit code and the message's first words.
   */
  static Outcome refused(CliRunner.Result res, Path out, String what, String command, Set<Integer> exits,
      String... names) {
    String form = ErrorForm.check(res, command, exits, List.of(names));
    if (form != null) {
      return new Outcome(null, what + ": " + form);
    }
    List<String> errors = res.errLines().stream().filter(l -> !l.startsWith("volmr: warning:")).toList();
    String msg = errors.get(0).substring(errors.get(0).indexOf(": error: ") + ": error: ".length());
    if (UNEXPECTED.matcher(msg).find()) {
      return new Outcome(null, "unexpected exception: " + what + " -> " + clip(res.err));
    }
    if (Files.exists(out.resolve("_SUCCESS"))) {
      return new Outcome(null, "_SUCCESS left after a failure: " + what);
    }
    return new Outcome("exit " + res.exit + ": " + firstWords(msg), null);
  }

  /** The message without paths, numbers or quoted values, first five words: a class of refusals. */
  static String firstWords(String msg) {
    String s = msg.replaceAll("^\\S*[/\\\\.]\\S*?: ", "").replaceAll("'[^']*'", "'…'").replaceAll("-?\\d[\\d.eE+-]*", "N");
    String[] w = s.split("\\s+");
    return String.join(" ", Arrays.copyOf(w, Math.min(5, w.length))).replaceAll("[:,]$", "");
  }

  static String clip(String s) {
    String t = s.strip().replace('\n', '|');
    return t.length() > 400 ? t.substring(0, 400) + "..." : t;
  }

}
