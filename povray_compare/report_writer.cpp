#include "povray_compare/report_writer.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "povray_compare/image_compare.h"

namespace illum::pov {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw Error(Status::io_error, path.string(), "cannot write the report");
  }
  fs::rename(tmp, path);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string seconds(double s) { return s < 0.0 ? "&ndash;" : fixed(s, 3) + " s"; }

std::string percent(double fraction) { return fixed(100.0 * fraction, fraction < 0.01 ? 3 : 2) + "%"; }

json metrics_json(const ComparisonMetrics& m) {
  return {{"width", m.width},
          {"height", m.height},
          {"pixels", m.pixels},
          {"silhouette_pixels", m.silhouette_pixels},
          {"compared_pixels", m.compared_pixels},
          {"over_1_255", m.over_1},
          {"over_5_255", m.over_5},
          {"fraction_over_1_255", m.fraction_over_1},
          {"fraction_over_5_255", m.fraction_over_5},
          {"tolerance", m.tolerance},
          {"over_tolerance", m.over_tolerance},
          {"fraction_over_tolerance", m.fraction_over_tolerance},
          {"hard_limit", m.hard_limit},
          {"over_hard_limit", m.over_hard_limit},
          {"max_diff", m.max_diff},
          {"max_diff_255", m.max_diff * 255.0},
          {"max_at", {m.max_x, m.max_y}},
          {"mean_abs_diff", m.mean_abs_diff},
          {"mean_signed_diff", m.mean_signed_diff},
          {"all_pixels",
           {{"mean_error", m.all_mean_error},
            {"rms_error", m.all_rms_error},
            {"psnr_db", m.all_psnr},
            {"max_error", m.all_max_error},
            {"over_1_255", m.all_over_1},
            {"over_5_255", m.all_over_5}}}};
}

json result_json(const ComparisonResult& r) {
  const Timings& t = r.timings;
  json approximations = json::array();
  for (const Approximation& a : r.approximations) approximations.push_back({{"where", a.where}, {"what", a.what}});
  json j = {{"scene", r.scene_name},
            {"scene_file", r.scene_file},
            {"method", r.method},
            {"model", r.model},
            {"shading", r.shading},
            {"pass", r.pass.empty() ? "combined" : r.pass},
            {"resolution", {r.width, r.height}},
            {"samples", r.samples},
            {"max_depth", r.max_depth},
            {"objects", r.objects},
            {"triangles", r.triangles},
            {"lights", r.lights},
            {"povray_version", r.povray_version},
            {"heat_map_full_scale", r.heat_full_scale},
            {"metrics", metrics_json(r.metrics)},
            {"timings",
             {{"ours", {{"parse", t.ours_parse}, {"render", t.ours_render}, {"total", t.ours_total()}}},
              {"povray",
               {{"scene_parse", t.ours_parse},
                {"sdl_export", t.sdl_export},
                {"process", t.povray_process},
                {"povray_parse", t.povray_parse},
                {"povray_bounding", t.povray_bounding},
                {"povray_radiosity", t.povray_radiosity},
                {"povray_trace", t.povray_trace},
                {"total", t.povray_total()}}}}},
            {"approximations", approximations},
            {"notes", r.notes},
            {"exact", r.approximations.empty() && r.method != "radiosity"}};
  if (r.thresholds) {
    const Thresholds& th = *r.thresholds;
    json checks = json::array();
    for (const Check& c : r.verdict.checks)
      checks.push_back({{"name", c.name}, {"value", c.value}, {"limit", c.limit}, {"pass", c.pass}});
    j["thresholds"] = {{"kind", th.kind},
                       {"tolerance_255", th.tolerance_255},
                       {"max_fraction_over_tolerance", th.max_fraction_over_tolerance},
                       {"hard_limit_255", th.hard_limit_255},
                       {"max_pixels_over_hard_limit", th.max_pixels_over_hard_limit},
                       {"why", th.why}};
    if (th.max_mean_abs_diff) j["thresholds"]["max_mean_abs_diff"] = *th.max_mean_abs_diff;
    j["verdict"] = {{"pass", r.verdict.pass}, {"checks", checks}};
  } else {
    j["verdict"] = nullptr;
  }
  return j;
}

const char* kStyle = R"CSS(
:root { --bg:#f6f7f9; --card:#fff; --ink:#1d2330; --muted:#667085; --line:#e4e7ec;
        --pass:#0f7b4a; --passbg:#e3f6ec; --fail:#b42318; --failbg:#fdecea; --accent:#3b5bdb; }
* { box-sizing: border-box; }
body { margin:0; font:15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color:var(--ink); background:var(--bg); }
header { background:#1d2330; color:#fff; padding:20px 32px; }
header h1 { margin:0 0 4px; font-size:22px; font-weight:600; }
header .sub { color:#c3c9d6; font-size:14px; }
main { padding:24px 32px 48px; max-width:1500px; margin:0 auto; }
.card { background:var(--card); border:1px solid var(--line); border-radius:10px; padding:18px 22px; margin-bottom:20px; }
.card h2 { margin:0 0 12px; font-size:17px; }
.verdict { display:inline-block; padding:4px 12px; border-radius:999px; font-weight:700; letter-spacing:.04em; }
.verdict.pass { color:var(--pass); background:var(--passbg); }
.verdict.fail { color:var(--fail); background:var(--failbg); }
.verdict.none { color:var(--muted); background:#eef0f4; }
.images { display:grid; grid-template-columns:repeat(3, minmax(0,1fr)); gap:16px; }
figure { margin:0; }
figure img { width:100%; height:auto; display:block; border-radius:6px; border:1px solid var(--line); background:#000; image-rendering:pixelated; }
figcaption { font-weight:600; margin:6px 0 0; }
figcaption span { font-weight:400; color:var(--muted); font-size:13px; }
.legend { height:12px; border-radius:3px; margin-top:6px; background:linear-gradient(to right, LEGEND); }
.legend-labels { display:flex; justify-content:space-between; color:var(--muted); font-size:12px; }
table { border-collapse:collapse; width:100%; }
td, th { text-align:left; padding:6px 10px; border-bottom:1px solid var(--line); vertical-align:top; }
th { color:var(--muted); font-weight:500; width:40%; }
td.num { font-variant-numeric:tabular-nums; }
.ok { color:var(--pass); font-weight:600; } .bad { color:var(--fail); font-weight:600; }
.cols { display:grid; grid-template-columns:1fr 1fr; gap:20px; }
.bar { height:14px; border-radius:3px; background:var(--accent); display:inline-block; vertical-align:middle; }
.bar.pov { background:#f08c00; }
ul { margin:0; padding-left:20px; } li { margin:3px 0; }
.muted { color:var(--muted); }
code { background:#eef0f4; padding:1px 5px; border-radius:4px; font-size:13px; }
@media (max-width: 900px) { .images, .cols { grid-template-columns:1fr; } }
)CSS";

std::string legend_gradient() {
  std::string g;
  for (int i = 0; i <= 8; ++i) {
    const glm::vec3 c = heat_colour(i / 255.0);
    if (i) g += ", ";
    g += "rgb(" + std::to_string(static_cast<int>(c.r * 255)) + "," + std::to_string(static_cast<int>(c.g * 255)) +
         "," + std::to_string(static_cast<int>(c.b * 255)) + ")";
  }
  return g;
}

std::string style() {
  std::string s = kStyle;
  s.replace(s.find("LEGEND"), 6, legend_gradient());
  return s;
}

// Shading applies to the rasterizer only; the other methods say how they shade.
std::string shading_label(const ComparisonResult& r) {
  if (r.method == "raster") return html_escape(r.shading) + " shading";
  return r.method == "raytrace" ? "shaded per ray" : "patches, Gouraud-interpolated";
}

// The difference at stop `eighths` of the heat map's ramp (heat_colour).
std::string legend_label(double full_scale, int eighths) {
  const double v = full_scale * 255.0 * eighths / 8.0;
  return "<span>" + fixed(v, std::abs(v - std::round(v)) < 1e-9 ? 0 : 1) + "/255</span>";
}

std::string verdict_badge(const ComparisonResult& r) {
  if (!r.thresholds) return "<span class=\"verdict none\">NO THRESHOLDS</span>";
  return r.verdict.pass ? "<span class=\"verdict pass\">PASS</span>" : "<span class=\"verdict fail\">FAIL</span>";
}

std::string row(const std::string& name, const std::string& value) {
  return "<tr><th>" + name + "</th><td class=\"num\">" + value + "</td></tr>\n";
}

std::string bar(double value, double max, bool pov) {
  const double w = max > 0.0 ? 100.0 * value / max : 0.0;
  return "<span class=\"bar" + std::string(pov ? " pov" : "") + "\" style=\"width:" + fixed(std::max(w, 0.5), 1) +
         "%\"></span>";
}

std::string report_html(const ComparisonResult& r) {
  const ComparisonMetrics& m = r.metrics;
  const Timings& t = r.timings;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>Illum vs POV-Ray: " +
                  html_escape(r.scene_name) + "</title>\n<style>" + style() + "</style></head>\n<body>\n";
  h += "<header><h1>Illum vs POV-Ray &mdash; " + html_escape(r.scene_name) +
       (r.pass.empty() ? std::string() : ", the " + html_escape(r.pass) + " pass") + "</h1><div class=\"sub\">" +
       html_escape(r.method) + " &middot; " + html_escape(r.model) + " model &middot; " +
       shading_label(r) +
       " &middot; " + std::to_string(r.width) + "&times;" + std::to_string(r.height) + ", " +
       std::to_string(r.samples) + " sample" + (r.samples == 1 ? "" : "s") + " per pixel &middot; " +
       std::to_string(r.triangles) + " triangles, " + std::to_string(r.lights) + " light" +
       (r.lights == 1 ? "" : "s") + " &middot; POV-Ray " + html_escape(r.povray_version) + "</div></header>\n<main>\n";

  // Verdict.
  h += "<section class=\"card\" id=\"verdict\"><h2>Verdict " + verdict_badge(r) + "</h2>\n";
  if (r.thresholds) {
    h += "<table>\n";
    for (const Check& c : r.verdict.checks) {
      // Fractions read best as percentages, the mean as grey levels.
      auto show = [&](double v) {
        if (c.name.rfind("fraction", 0) == 0) return percent(v);
        if (c.name == "mean difference") return fixed(v * 255.0, 3) + "/255";
        return fixed(v, 0);
      };
      h += "<tr><th>" + html_escape(c.name) + "</th><td class=\"num " + (c.pass ? "ok" : "bad") + "\">" +
           show(c.value) + " (limit " + show(c.limit) + ")</td></tr>\n";
    }
    h += "</table>\n<p class=\"muted\">Thresholds: " + html_escape(r.thresholds->kind) +
         (r.thresholds->why.empty() ? "" : " &mdash; " + html_escape(r.thresholds->why)) + "</p>\n";
  } else {
    h += "<p class=\"muted\">No thresholds given (pass <code>--thresholds FILE</code> to judge).</p>\n";
  }
  h += "</section>\n";

  // Images.
  h += "<section class=\"card\" id=\"images\"><h2>Images</h2><div class=\"images\">\n"
       "<figure><img id=\"img-ours\" src=\"ours.png\" alt=\"Illum's render\"><figcaption>Illum <span>(" +
       html_escape(r.method) + ")</span></figcaption></figure>\n"
       "<figure><img id=\"img-povray\" src=\"povray.png\" alt=\"POV-Ray's render\"><figcaption>POV-Ray 3.7 "
       "<span>(reference)</span></figcaption></figure>\n"
       "<figure><img id=\"img-diff\" src=\"diff.png\" alt=\"Difference heat map\"><figcaption>Difference "
       "<span>(largest channel; silhouettes greyed out)</span></figcaption>"
       "<div class=\"legend\"></div><div class=\"legend-labels\"><span>0</span>" +
       legend_label(r.heat_full_scale, 1) + legend_label(r.heat_full_scale, 3) + legend_label(r.heat_full_scale, 5) +
       "<span>&ge; " + fixed(r.heat_full_scale * 255.0, 0) + "/255</span></div></figure>\n</div></section>\n";

  // Metrics and timings.
  h += "<div class=\"cols\">\n<section class=\"card\" id=\"metrics\"><h2>Metrics</h2><table>\n";
  h += row("Pixels compared (away from silhouettes)",
           std::to_string(m.compared_pixels) + " of " + std::to_string(m.pixels) + " (" +
               std::to_string(m.silhouette_pixels) + " at silhouettes)");
  h += row("Differ by &gt; 1/255", std::to_string(m.over_1) + " (" + percent(m.fraction_over_1) + ")");
  h += row("Differ by &gt; 5/255", std::to_string(m.over_5) + " (" + percent(m.fraction_over_5) + ")");
  if (std::abs(m.tolerance * 255.0 - 1.0) > 1e-9)
    h += row("Differ by &gt; " + fixed(m.tolerance * 255.0, 1) + "/255 (scene tolerance)",
             std::to_string(m.over_tolerance) + " (" + percent(m.fraction_over_tolerance) + ")");
  h += row("Largest difference", fixed(m.max_diff * 255.0, 2) + "/255 at (" + std::to_string(m.max_x) + ", " +
                                      std::to_string(m.max_y) + ")");
  h += row("Mean difference", fixed(m.mean_abs_diff * 255.0, 3) + "/255");
  h += row("Mean signed difference (Illum &minus; POV-Ray)", fixed(m.mean_signed_diff * 255.0, 3) + "/255");
  h += row("Whole image: RMS error / PSNR",
           fixed(m.all_rms_error * 255.0, 3) + "/255 &middot; " + fixed(m.all_psnr, 1) + " dB");
  h += row("Whole image: differ by &gt; 1/255, &gt; 5/255",
           std::to_string(m.all_over_1) + ", " + std::to_string(m.all_over_5));
  h += "</table></section>\n";

  const double longest = std::max(t.ours_total(), t.povray_total());
  h += "<section class=\"card\" id=\"timings\"><h2>Timings</h2><table>\n";
  h += row("Illum total (parse + render)", seconds(t.ours_total()) + " " + bar(t.ours_total(), longest, false));
  h += row("POV-Ray total (parse + SDL + POV-Ray)",
           seconds(t.povray_total()) + " " + bar(t.povray_total(), longest, true));
  h += row("Scene file parsing", seconds(t.ours_parse));
  h += row("Illum render (geometry, acceleration, render)", seconds(t.ours_render));
  h += row("SDL export", seconds(t.sdl_export));
  h += row("POV-Ray process (start-up, parsing, render)", seconds(t.povray_process));
  h += row("&nbsp;&nbsp;POV-Ray's parse / bounding time", seconds(t.povray_parse) + " / " + seconds(t.povray_bounding));
  h += row("&nbsp;&nbsp;POV-Ray's radiosity / trace time",
           seconds(t.povray_radiosity) + " / " + seconds(t.povray_trace));
  h += "</table></section>\n</div>\n";

  // Approximations and notes.
  h += "<section class=\"card\" id=\"approximations\"><h2>Approximations</h2>\n";
  if (r.approximations.empty()) {
    h += "<p>None: POV-Ray was given an exact equivalent of the scene.</p>\n";
  } else {
    h += "<ul>\n";
    for (const Approximation& a : r.approximations)
      h += "<li><code>" + html_escape(a.where) + "</code>: " + html_escape(a.what) + "</li>\n";
    h += "</ul>\n";
  }
  if (!r.notes.empty()) {
    h += "<h2 style=\"margin-top:14px\">Notes</h2><ul>\n";
    for (const std::string& n : r.notes) h += "<li>" + html_escape(n) + "</li>\n";
    h += "</ul>\n";
  }
  h += "<p class=\"muted\">Silhouette pixels (where a 3&times;3 neighbourhood changes coverage, object, material, "
       "shadow or spotlight edge) are excluded from the counts: there the result depends on which side of an "
       "edge a ray falls.</p></section>\n";

  h += "<section class=\"card\" id=\"files\"><h2>Files</h2><p>"
       "<a href=\"scene.pov\">scene.pov</a> &middot; <a href=\"scene.ini\">scene.ini</a> &middot; "
       "<a href=\"povray.log\">povray.log</a> &middot; <a href=\"report.json\">report.json</a> &middot; "
       "<a href=\"ours_linear.png\">ours_linear.png</a> &middot; <a href=\"povray_linear.png\">povray_linear.png</a>"
       " &middot; scene file <code>" + html_escape(r.scene_file) + "</code></p></section>\n";
  // Records each image's decoded size (data-loaded="WxH"), so that a
  // headless browser test can tell a broken image from a shown one.
  h += "</main>\n<script>\nfor (const img of document.images) {\n"
       "  const mark = () => img.setAttribute('data-loaded', img.naturalWidth + 'x' + img.naturalHeight);\n"
       "  if (img.complete && img.naturalWidth) mark(); else img.addEventListener('load', mark);\n}\n"
       "</script>\n</body></html>\n";
  return h;
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string report_json(const ComparisonResult& result) { return result_json(result).dump(2) + "\n"; }

void write_report(const ComparisonResult& result, const fs::path& dir) {
  write_file(dir / "report.json", report_json(result));
  write_file(dir / "report.html", report_html(result));
}

void write_suite_index(const std::vector<SuiteEntry>& entries, const fs::path& dir) {
  json list = json::array();
  int passed = 0, failed = 0, errors = 0;
  std::string rows;
  for (const SuiteEntry& e : entries) {
    const std::string name = html_escape(e.name);
    if (!e.result) {
      ++errors;
      list.push_back({{"scene", e.name}, {"error", e.error}});
      rows += "<tr><td><b>" + name + "</b></td><td><span class=\"verdict fail\">ERROR</span></td><td colspan=\"4\">" +
              html_escape(e.error) + "</td></tr>\n";
      continue;
    }
    const ComparisonResult& r = *e.result;
    json j = result_json(r);
    j["report"] = e.name + "/report.html";
    list.push_back(j);
    if (r.thresholds) (r.verdict.pass ? passed : failed)++;
    const std::string link = html_escape(e.name) + "/";
    rows += "<tr><td><a href=\"" + link + "report.html\"><b>" + name + "</b></a><br><span class=\"muted\">" +
            html_escape(r.method) + " &middot; " + html_escape(r.model) + " &middot; " + shading_label(r) +
            "</span></td><td>" + verdict_badge(r) + "</td><td class=\"num\">" + percent(r.metrics.fraction_over_1) +
            " &gt; 1/255<br>" + std::to_string(r.metrics.over_5) + " px &gt; 5/255<br>max " +
            fixed(r.metrics.max_diff * 255.0, 1) + "/255</td><td class=\"num\">Illum " +
            seconds(r.timings.ours_total()) + "<br>POV-Ray " + seconds(r.timings.povray_total()) + "</td><td>" +
            std::to_string(r.approximations.size()) + "</td><td class=\"thumbs\"><img src=\"" + link +
            "ours.png\" alt=\"Illum\"><img src=\"" + link + "povray.png\" alt=\"POV-Ray\"><img src=\"" + link +
            "diff.png\" alt=\"difference\"></td></tr>\n";
  }
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Illum vs POV-Ray: "
                   "reference scenes</title>\n<style>" +
                   style() +
                   "th { width:auto; } td { white-space:nowrap; } td.thumbs { width:1%; }"
                   ".thumbs img { height:72px; margin-right:6px; border-radius:4px; border:1px solid var(--line); }"
                   "</style></head>\n<body><header><h1>Illum vs POV-Ray &mdash; reference scenes</h1><div "
                   "class=\"sub\">" +
                   std::to_string(entries.size()) + " scenes &middot; " + std::to_string(passed) + " pass &middot; " +
                   std::to_string(failed) + " fail &middot; " + std::to_string(errors) +
                   " errors</div></header>\n<main><section class=\"card\"><table>\n<tr><th>Scene</th><th>Verdict</th>"
                   "<th>Differences</th><th>Time</th><th>Approx.</th><th>Illum &middot; POV-Ray &middot; "
                   "difference</th></tr>\n" +
                   rows + "</table></section></main></body></html>\n";
  write_file(dir / "index.html", h);
  write_file(dir / "index.json", json{{"scenes", list}, {"passed", passed}, {"failed", failed}, {"errors", errors}}
                                         .dump(2) + "\n");
}

}  // namespace illum::pov
