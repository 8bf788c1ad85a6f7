#include "golden_report.h"

#include <fmt/format.h>

#include <algorithm>

namespace peabody::cli {

namespace {

std::string plural(long long n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

std::string thresholds_text(const CompareThresholds& t, long long pixels) {
    return fmt::format("value {}, failing {}% ({} of {}), max error {}", t.value, 100 * t.failing_fraction,
                       plural(static_cast<long long>(t.failing_fraction * static_cast<double>(pixels)), "pixel"),
                       pixels, t.max_error);
}

long long pixels_of(const GoldenRun& run) {
    long long w = 0, h = 0;
    char x = 0;
    if (std::sscanf(run.manifest.render.resolution.c_str(), "%lld%c%lld", &w, &x, &h) != 3) return 0;
    return w * h;
}

std::string escape_html(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

// A file name in an attribute: the characters a URL may not hold as they are.
std::string escape_url(const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
        if (std::isalnum(c) || std::string_view("-_.~/").find(static_cast<char>(c)) != std::string_view::npos)
            out += static_cast<char>(c);
        else
            out += fmt::format("%{:02X}", c);
    }
    return out;
}

// "exact, every pixel the same (why)" or "within thresholds (why)": what
// the table and the report say of the rule.
std::string rule_text(const GoldenRule& rule) {
    return fmt::format("{} ({})", rule.exact ? "exact, every pixel the same" : "within thresholds", rule.why);
}

}  // namespace

GoldenRule golden_rule(const GoldenManifest& m, const std::string& peabody_version, const std::string& embree_version,
                       const std::string& embree_isa) {
    GoldenRule rule;
    auto embree = [](const std::string& version, const std::string& isa) {
        return fmt::format("Embree {} ({} kernels)", version, isa);
    };
    if (m.embree_version.empty() || m.embree_isa.empty()) {
        rule.why = "the manifest does not say which Embree recorded it; peabody golden record adds it";
        // What the check said before the rule existed: another peabody.
        if (m.peabody_version != peabody_version)
            rule.why += fmt::format("; recorded by peabody {}, this is peabody {}", m.peabody_version, peabody_version);
        rule.thresholds = m.thresholds;
        return rule;
    }
    const std::string recorded = fmt::format("peabody {}, {}", m.peabody_version, embree(m.embree_version, m.embree_isa));
    if (m.peabody_version == peabody_version && m.embree_version == embree_version && m.embree_isa == embree_isa) {
        rule.exact = true;
        rule.why = fmt::format("recorded with {}, as here", recorded);
        rule.thresholds = CompareThresholds{0, 0, 0};  // any difference fails
        return rule;
    }
    rule.why = fmt::format("recorded with {}; here peabody {}, {}", recorded, peabody_version,
                           embree(embree_version, embree_isa));
    rule.thresholds = m.thresholds;
    return rule;
}

std::string FrameVerdict::verdict(const CompareThresholds& t) const {
    if (!problem.empty()) return "FAIL: " + problem;
    const ImageComparison& c = comparison;
    if (c.pass) return "pass";
    std::string why;
    if (c.failing > c.allowed)
        why = fmt::format("{} past {} ({} allowed)", plural(c.failing, "pixel"), t.value, c.allowed);
    if (!(c.max_error <= t.max_error))
        why += fmt::format("{}max error {:.5g} > {} at x={} y={} {}", why.empty() ? "" : "; ", c.max_error, t.max_error,
                           c.max_x, c.max_y, c.max_channel);
    return "FAIL: " + why;
}

std::string golden_table(const GoldenRun& run, const std::vector<FrameVerdict>& frames) {
    const GoldenManifest& m = run.manifest;
    std::string out = fmt::format("golden check {}: {} of {}, {}, {} spp\n", run.dir, plural(static_cast<long long>(frames.size()), "frame"),
                                  run.scene, m.render.resolution, m.render.spp);
    out += fmt::format("rule: {}\n", rule_text(run.rule));
    if (!run.rule.exact) out += fmt::format("thresholds: {}\n", thresholds_text(run.rule.thresholds, pixels_of(run)));
    out += fmt::format("{:>8}  {:>10}  {:>9}  {}\n", "frame", "max error", "failing", "verdict");
    size_t passed = 0;
    for (const FrameVerdict& f : frames) {
        passed += f.pass();
        if (f.problem.empty())
            out += fmt::format("{:>8}  {:>10.5f}  {:>8.3f}%  {}\n", f.frame, f.comparison.max_error,
                               f.comparison.failing_percent(), f.verdict(run.rule.thresholds));
        else
            out += fmt::format("{:>8}  {:>10}  {:>9}  {}\n", f.frame, "-", "-", f.verdict(run.rule.thresholds));
    }
    out += passed == frames.size()
               ? fmt::format("all {} pass\n", plural(static_cast<long long>(frames.size()), "frame"))
               : fmt::format("{} of {} failed\n", frames.size() - passed, plural(static_cast<long long>(frames.size()), "frame"));
    return out;
}

std::string golden_html(const GoldenRun& run, const std::vector<FrameVerdict>& frames) {
    const GoldenManifest& m = run.manifest;
    const size_t failed = static_cast<size_t>(std::count_if(frames.begin(), frames.end(), [](const FrameVerdict& f) { return !f.pass(); }));
    std::string h;
    h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    h += fmt::format("<title>golden check {}: {}</title>\n", escape_html(run.dir), failed ? "FAIL" : "pass");
    h += "<style>\n"
         "body { font-family: sans-serif; background: #202020; color: #ddd; margin: 1.5em; }\n"
         "table { border-collapse: collapse; }\n"
         "td, th { padding: 0.2em 0.8em; text-align: right; border-bottom: 1px solid #444; }\n"
         "td.verdict, th.verdict { text-align: left; }\n"
         ".pass { color: #8c8; } .fail { color: #f66; font-weight: bold; }\n"
         ".frame { margin: 2em 0; } .images { display: flex; gap: 1em; flex-wrap: wrap; }\n"
         "figure { margin: 0; } figcaption { text-align: center; margin-top: 0.3em; }\n"
         "img { image-rendering: pixelated; min-width: 320px; border: 1px solid #444; }\n"
         "code { color: #fff; }\n"
         "</style>\n</head>\n<body>\n";
    h += fmt::format("<h1>golden check <code>{}</code>: <span class=\"{}\">{}</span></h1>\n", escape_html(run.dir),
                     failed ? "fail" : "pass",
                     failed ? fmt::format("{} of {} failed", failed, plural(static_cast<long long>(frames.size()), "frame"))
                            : fmt::format("all {} pass", plural(static_cast<long long>(frames.size()), "frame")));
    std::string rule = rule_text(run.rule);
    if (!run.rule.exact) rule += ": " + thresholds_text(run.rule.thresholds, pixels_of(run));
    h += fmt::format("<p>Scene <code>{}</code>, {}, {} spp, {} fps.<br>Rule: {}.</p>\n", escape_html(run.scene),
                     escape_html(m.render.resolution), m.render.spp, m.render.fps, escape_html(rule));
    h += "<table>\n<tr><th>frame</th><th>max error</th><th>failing</th><th class=\"verdict\">verdict</th></tr>\n";
    for (const FrameVerdict& f : frames) {
        const std::string verdict = escape_html(f.verdict(run.rule.thresholds));
        const std::string cls = f.pass() ? "pass" : "fail";
        const std::string cell = f.pass() ? verdict : fmt::format("<a href=\"#frame{}\">{}</a>", f.frame, verdict);
        if (f.problem.empty())
            h += fmt::format("<tr><td>{}</td><td>{:.5f}</td><td>{:.3f}%</td><td class=\"verdict {}\">{}</td></tr>\n",
                             f.frame, f.comparison.max_error, f.comparison.failing_percent(), cls, cell);
        else
            h += fmt::format("<tr><td>{}</td><td>-</td><td>-</td><td class=\"verdict {}\">{}</td></tr>\n", f.frame, cls, cell);
    }
    h += "</table>\n";
    for (const FrameVerdict& f : frames) {
        if (f.pass()) continue;
        h += fmt::format("<div class=\"frame\" id=\"frame{}\">\n<h2>frame {}: <span class=\"fail\">{}</span></h2>\n",
                         f.frame, f.frame, escape_html(f.verdict(run.rule.thresholds)));
        h += "<div class=\"images\">\n";
        auto figure = [&](const std::string& file, const char* caption) {
            if (!file.empty())
                h += fmt::format("<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                                 escape_url(file), caption, caption);
        };
        figure(f.reference_png, "reference");
        figure(f.new_png, "new");
        figure(f.diff_png, "difference (red: failing)");
        h += "</div>\n";
        std::string files;
        for (const std::string* file : {&f.new_exr, &f.diff_exr})
            if (!file->empty())
                files += fmt::format("{}<a href=\"{}\"><code>{}</code></a>", files.empty() ? "" : ", ", escape_url(*file),
                                     escape_html(*file));
        if (!files.empty()) h += fmt::format("<p>Scene-linear: {}.</p>\n", files);
        h += "</div>\n";
    }
    h += "</body>\n</html>\n";
    return h;
}

}  // namespace peabody::cli
