// Rendering plots with an external gnuplot: a check that gnuplot can be run, and a renderer that
// turns a gnuplot script into an SVG file.
//
// How it works. RenderGnuplot writes the script to a private temporary file and runs
//
//   gnuplot -e "set encoding utf8; set terminal svg size 900,600 dynamic enhanced font 'sans,12';
//               set output '<output_path>.tmp-XXXXXX'"  <temporary script>
//
// with stdin from /dev/null (a `pause -1` cannot hang) and stdout + stderr captured. The caller
// passes the output path; the script must therefore NOT contain `set terminal` or `set output`
// (nor their abbreviations `set t`, `set o`, …): such a script is refused before gnuplot runs,
// because it would send the plot somewhere else. Everything else (titles, axes, multiplot,
// inline data blocks `$data << EOD`) is up to the script. Since the SVG terminal is `enhanced`,
// `_` and `^` in labels are subscripts and superscripts ("h_{min}"); write `\\_` for a literal one.
//
// Atomicity: gnuplot draws into `<output_path>.tmp-XXXXXX` in the same directory, and only when it
// exits with status 0 and the file is non-empty is that file renamed onto output_path (rename(2)
// is atomic within a file system). On any failure the temporary file is removed, so output_path
// is either the complete previous file, the complete new one, or absent — never half-written.
//
// Errors name the problem: "gnuplot not found" (with the Debian package, gnuplot-nox), or
// gnuplot's own message with its line number translated back to the script and the offending
// script line quoted, e.g.
//   gnuplot rejected the plot script (exit status 1):
//   script line 2: undefined function: foo
//   [script line 2: "plot foo(x)"]
//
// The executable is `gnuplot` on PATH unless the environment variable BEARINGCAL_GNUPLOT names
// another one (a path or a name); tests use that to simulate a machine without gnuplot.
//
// Example:
//   std::string version, error;
//   if (GnuplotAvailable(&version)) {                        // version: "gnuplot 5.4 patchlevel 4"
//     const std::string script = "set title 'demo'\nplot sin(x) title 'sin x'\n";
//     if (!RenderGnuplot(script, "/tmp/demo.svg", &error)) std::cerr << error << "\n";
//   }
#ifndef BEARINGCAL_REPORTS_GNUPLOT_H_
#define BEARINGCAL_REPORTS_GNUPLOT_H_

#include <string>

namespace bearingcal {

// The terminal line RenderGnuplot sets before the script runs.
inline constexpr char kGnuplotSvgTerminal[] =
    "set terminal svg size 900,600 dynamic enhanced font 'sans,12'";

// The gnuplot executable that will be run: $BEARINGCAL_GNUPLOT if set and non-empty, else
// "gnuplot".
std::string GnuplotExecutable();

// True if `gnuplot --version` runs and exits with status 0; then *version (if not null) holds its
// output without the trailing newline, e.g. "gnuplot 5.4 patchlevel 4". False if gnuplot is not
// installed or does not work; *version is then left unchanged.
bool GnuplotAvailable(std::string* version);

// A gnuplot string literal in single quotes ('' stands for one quote inside).
std::string GnuplotQuote(const std::string& s);

// Renders `script` to an SVG at output_path (see the file comment for the terminal, what the
// script may contain and the atomic write). The directory of output_path must exist. Returns
// false with *error (if not null) saying why: the script sets terminal/output, gnuplot is missing,
// gnuplot rejected the script (its message, with the script line), it produced no output, or a
// temporary file could not be created or renamed (with the path and the system's reason).
bool RenderGnuplot(const std::string& script, const std::string& output_path, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_GNUPLOT_H_
