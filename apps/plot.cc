#include "plot.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace strnav::app {

std::string GnuplotQuote(const std::string& path) {
  std::string q = "'";
  for (char c : path) {
    if (c == '\'')
      q += "''";
    else
      q += c;
  }
  return q + "'";
}

bool RunGnuplot(const std::string& script, const std::string& png_path, std::string* note) {
  namespace fs = std::filesystem;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    *note = "gnuplot not found (apt-get install gnuplot-nox): " + png_path + " not drawn";
    return false;
  }
  // Labels are plain text: in gnuplot's enhanced mode `agmpc_nlp` would print a subscript.
  std::string plain = script;
  for (size_t at = plain.find("set terminal pngcairo"); at != std::string::npos;
       at = plain.find("set terminal pngcairo", at + 1)) {
    plain.insert(at + std::string("set terminal pngcairo").size(), " noenhanced");
  }
  const std::string tmp_png = png_path + ".tmp.png";
  const std::string tmp_script = png_path + ".gp.tmp";
  {
    std::ofstream s(tmp_script);
    s << "out = " << GnuplotQuote(tmp_png) << "\n" << plain << "\n";
    if (!s) {
      *note = "cannot write " + tmp_script;
      return false;
    }
  }
  const std::string cmd =
      "gnuplot " + GnuplotQuote(tmp_script) + " 2>" + GnuplotQuote(tmp_script + ".err");
  // GnuplotQuote's '' escaping is also valid for sh single quotes only without
  // embedded quotes; paths with a quote are rare and then simply fail to plot.
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !fs::exists(tmp_png)) {
    std::ifstream err(tmp_script + ".err");
    std::string line;
    std::getline(err, line);
    *note = "gnuplot failed for " + png_path + (line.empty() ? "" : ": " + line);
    fs::remove(tmp_script, ec);
    fs::remove(tmp_script + ".err", ec);
    fs::remove(tmp_png, ec);
    return false;
  }
  fs::rename(tmp_png, png_path, ec);
  fs::remove(tmp_script, ec);
  fs::remove(tmp_script + ".err", ec);
  if (ec) {
    *note = "cannot rename to " + png_path + ": " + ec.message();
    return false;
  }
  return true;
}

}  // namespace strnav::app
