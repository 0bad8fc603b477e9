package org.volmr.testutil;

import java.util.List;
import java.util.Set;
import java.util.regex.Pattern;

/**
 * The form every error of {@code volmr} must have (docs/usage.md, "Exit codes"): an exit code the
 * case allows, exactly one {@code volmr CMD: error: } line on stderr (warnings may come before it),
 * no stack trace, no name of a Java or library class or feature, and the file or option the fault
 * is in named on the line. One place for the rule: the fuzzer's refusals and ErrorFormTest's probe
 * cases are checked by {@link #check}.
 */
public final class ErrorForm {
  /** Names of Java's and the libraries' classes, packages and features, and their stock messages. */
  public static final Pattern LIBRARY = Pattern.compile("Exception|Error:|java\\.|javax\\.|com\\.fasterxml|Jackson"
      + "|JsonReadFeature|JsonParser|JsonToken|org\\.apache|picocli|URISyntax|Index -?\\d+ out of bounds|out of bounds for"
      + " length|NegativeArraySize|Cannot invoke|Cannot read field|because \"|OutOfMemory|StackOverflow");

  private ErrorForm() {}

  /**
   * The fault in {@code r}'s form, or null when it has the form.
   *
   * @param command the subcommand the line must name ({@code import}, {@code render}, ...)
   * @param exits the exit codes the case allows
   * @param names text the line must hold, one of them at least (the file or the option); none to skip
   */
  public static String check(CliRunner.Result r, String command, Set<Integer> exits, List<String> names) {
    String why = " (exit " + r.exit + ", stderr: " + clip(r.err) + ")";
    if (!exits.contains(r.exit)) {
      return "exit " + r.exit + ", expected one of " + exits + why;
    }
    if (r.err.contains("\tat ") || r.err.contains("Exception in thread")) {
      return "a stack trace" + why;
    }
    List<String> errors = r.errLines().stream().filter(l -> !l.startsWith("volmr: warning:")).toList();
    if (errors.size() != 1) {
      return errors.size() + " error lines, expected one" + why;
    }
    String line = errors.get(0);
    String prefix = "volmr " + command + ": error: ";
    if (!line.startsWith(prefix)) {
      return "the line does not start with '" + prefix + "'" + why;
    }
    String msg = line.substring(prefix.length());
    java.util.regex.Matcher m = LIBRARY.matcher(msg);
    if (m.find()) {
      return "a library's name in the message ('" + m.group() + "')" + why;
    }
    if (!names.isEmpty() && names.stream().noneMatch(msg::contains)) {
      return "the message names none of " + names + why;
    }
    return null;
  }

  static String clip(String s) {
    String t = s.strip().replace('\n', '|');
    return t.length() > 400 ? t.substring(0, 400) + "..." : t;
  }
}
