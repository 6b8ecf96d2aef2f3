// Charts through gnuplot (Debian's gnuplot-nox, pngcairo terminal), fed with the CSV
// a command writes anyway, so the data behind every figure is kept. Where gnuplot
// is absent the chart is skipped with a note (the CSV stays).
#pragma once

#include <string>

namespace strnav::app {

/// Runs `script` (gnuplot commands that plot into the file named by the variable
/// `out`, set first) writing `png_path` atomically. Returns false, with the reason in
/// *note, when gnuplot is missing or fails.
bool RunGnuplot(const std::string& script, const std::string& png_path, std::string* note);

/// Quotes a path for a gnuplot string literal.
std::string GnuplotQuote(const std::string& path);

}  // namespace strnav::app
