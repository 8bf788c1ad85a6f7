// `peabody fmt`: the canonical printer (src/core/printer.h, docs/fmt.md).
//
// What it promises: every construct printed as hand-written below; comments
// kept where they stand; meaning kept (the syntax tree of the printed text
// equals the tree of the original, positions aside, and a scene whose every
// file was formatted inspects the same); printing printed text changes
// nothing.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/inspect.h"
#include "core/loader.h"
#include "core/parser.h"
#include "core/posing.h"
#include "core/printer.h"
#include "motion/animation.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::inspect_json_of;
using peabody::test::read_text;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace fs = std::filesystem;

namespace {

struct Parsed {
    SourceManager sources;
    DiagnosticSink sink;
    ParsedFile file;
    std::string diagnostics() const { return format_diagnostics(sink, sources); }
};

std::unique_ptr<Parsed> parse(const std::string& text, const std::string& name = "in.env") {
    auto p = std::make_unique<Parsed>();
    const uint32_t file = p->sources.add_file(name, text);
    const uint32_t inclusion = p->sources.add_inclusion(file, InclusionKind::Root, {});
    p->file = parse_file(p->sources.file(file).text, inclusion, p->sink);
    return p;
}

std::string fmt_text(const std::string& text) {
    auto p = parse(text);
    EXPECT_FALSE(p->sink.has_errors()) << p->diagnostics();
    return print_file(p->file);
}

// ---- the syntax trees compared, positions aside ----

// Each difference is reported with the path to it ("statement 3 / body 1 /
// value / item 0: ...").
class TreeDiff {
public:
    std::string first;  // empty when the trees are equal

    void files(const ParsedFile& a, const ParsedFile& b) {
        statements(a.statements, b.statements, "");
        comments(a.comments_end, b.comments_end, "end of file comments");
    }

private:
    void differ(const std::string& where, const std::string& what) {
        if (first.empty()) first = where + ": " + what;
    }
    template <typename T>
    void same(const T& x, const T& y, const std::string& where, const char* what) {
        if (!(x == y)) differ(where, what);
    }

    void comments(const std::vector<Comment>& a, const std::vector<Comment>& b, const std::string& where) {
        if (a.size() != b.size()) return differ(where, fmt::format("{} comments against {}", a.size(), b.size()));
        // The text and the place (which list) matter; line breaks only
        // through that place (a blank line above the first comment of a
        // block is not kept, by design).
        for (size_t i = 0; i < a.size(); ++i) same(a[i].text, b[i].text, where, "comment text");
    }

    void names(const QualifiedName& a, const QualifiedName& b, const std::string& where) {
        same(a.parts, b.parts, where, "name");
    }

    void expr(const Expr* a, const Expr* b, const std::string& where) {
        if (!a || !b) {
            if (a != b) differ(where, "one expression is missing");
            return;
        }
        if (a->kind != b->kind) return differ(where, "expression kind");
        // Numbers exactly: the value, its unit's dimension and the spelling.
        same(a->number, b->number, where, "number value");
        same(a->dim, b->dim, where, "number dimension");
        same(a->has_unit, b->has_unit, where, "number unit");
        same(a->spelling, b->spelling, where, "number spelling");
        same(a->text, b->text, where, "string or function name");
        names(a->name, b->name, where);
        same(a->op, b->op, where, "operator");
        same(a->cast, b->cast, where, "cast");
        exprs(a->items, b->items, where);
    }
    void exprs(const std::vector<ExprPtr>& a, const std::vector<ExprPtr>& b, const std::string& where) {
        if (a.size() != b.size()) return differ(where, fmt::format("{} items against {}", a.size(), b.size()));
        for (size_t i = 0; i < a.size(); ++i) expr(a[i].get(), b[i].get(), where + fmt::format(" / item {}", i));
    }

    void statement(const Stmt& a, const Stmt& b, const std::string& where) {
        same(a.kind, b.kind, where, "statement kind");
        same(a.block, b.block, where, "construct kind");
        names(a.name, b.name, where);
        same(a.field, b.field, where, "field");
        expr(a.value.get(), b.value.get(), where + " / value");
        exprs(a.values, b.values, where + " / values");
        names(a.connect_from, b.connect_from, where + " / connect from");
        names(a.connect_to, b.connect_to, where + " / connect to");
        same(a.file, b.file, where, "file");
        exprs(a.args, b.args, where + " / args");
        same(a.params, b.params, where, "parameters");
        same(a.has_body, b.has_body, where, "has a body");
        comments(a.comments_before, b.comments_before, where + " / comments before");
        comments(a.comments_after, b.comments_after, where + " / comments after");
        comments(a.comments_open, b.comments_open, where + " / comments after '{'");
        comments(a.comments_close, b.comments_close, where + " / comments before '}'");
        statements(a.body, b.body, where + " / body");
    }
    void statements(const std::vector<StmtPtr>& a, const std::vector<StmtPtr>& b, const std::string& where) {
        if (a.size() != b.size()) return differ(where, fmt::format("{} statements against {}", a.size(), b.size()));
        for (size_t i = 0; i < a.size(); ++i)
            statement(*a[i], *b[i], where + fmt::format("{}statement {}", where.empty() ? "" : " / ", i));
    }
};

::testing::AssertionResult same_tree(const ParsedFile& a, const ParsedFile& b) {
    TreeDiff d;
    d.files(a, b);
    if (d.first.empty()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << d.first;
}

// Every language file shipped or used by the tests.
std::vector<fs::path> language_files() {
    std::vector<fs::path> files;
    for (const char* root : {PEABODY_SCENES, PEABODY_TEST_DATA})
        for (const auto& entry : fs::recursive_directory_iterator(root)) {
            const std::string ext = entry.path().extension().string();
            if (entry.is_regular_file() && (ext == ".env" || ext == ".fig" || ext == ".post" || ext == ".mgp"))
                files.push_back(entry.path());
        }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

// ---- the comparison itself can fail ----

TEST(TreeCompare, SeesEveryKindOfDifference) {
    const std::pair<const char*, const char*> differing[] = {
        {"x = 10deg;", "x = 10rad;"},             // unit
        {"x = 10deg;", "x = 10.0deg;"},           // spelling
        {"x = 1 + 2;", "x = 1 - 2;"},             // operator
        {"x = (1 + 2);", "x = 1 + 2;"},           // parentheses
        {"x = \"a\";", "x = \"b\";"},             // string
        {"x = (site)a.b;", "x = (joint)a.b;"},    // cast
        {"segment f.s;", "segment f.t;"},         // name
        {"x = 1; // a", "x = 1; // b"},           // comment text
        {"x = 1; // a", "// a\nx = 1;"},          // comment place
        {"figure f { }", "figure f;"},            // body
        {"attributes = a, b;", "attributes = a;"} // extra values
    };
    for (const auto& [a, b] : differing) {
        auto pa = parse(a), pb = parse(b);
        EXPECT_FALSE(same_tree(pa->file, pb->file)) << a << " | " << b;
        EXPECT_TRUE(same_tree(pa->file, parse(a)->file)) << a;
    }
}

// ---- canonical text, written by hand ----

struct Case {
    const char* name;
    const char* input;
    const char* expected;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Canonical : public ::testing::TestWithParam<Case> {};

TEST_P(Canonical, PrintsAsWritten) {
    const Case& c = GetParam();
    const std::string out = fmt_text(c.input);
    EXPECT_EQ(out, c.expected) << c.name;
    // The expected texts are canonical themselves.
    EXPECT_EQ(fmt_text(c.expected), c.expected) << c.name;
    EXPECT_TRUE(same_tree(parse(c.input)->file, parse(out)->file)) << c.name;
}

const Case kCases[] = {
    {"numbers keep their spelling and unit",
     "x=10deg;y=.5;z=1.5e-3m;w=12;v=0.50in;u=2E+3mm;t=100ms;",
     "x = 10deg;\ny = .5;\nz = 1.5e-3m;\nw = 12;\nv = 0.50in;\nu = 2E+3mm;\nt = 100ms;\n"},
    {"strings re-escaped, typeset quotes become double quotes",
     R"(a = "x\"y\\z"; b = ''joint4''; c = ''say "hi"''; d = "back\slash"; e = "";)",
     R"(a = "x\"y\\z";
b = "joint4";
c = "say \"hi\"";
d = "back\\slash";
e = "";
)"},
    {"operators and parentheses as written",
     "a=1+2*3-4/5;b=(1+2)*3;c=-2^2;d=-(2^2);e=t^-1;f=2^3^2;g=--x;h=a-(b-c);i=((x));",
     "a = 1 + 2 * 3 - 4 / 5;\nb = (1 + 2) * 3;\nc = -2^2;\nd = -(2^2);\ne = t^-1;\nf = 2^3^2;\ng = --x;\n"
     "h = a - (b - c);\ni = ((x));\n"},
    {"vectors, calls and casts",
     "v=(1,2,(3,4));e=();t=xyz(10deg,0,0)*trans(1,2,3);r=R(0,0,1)*T(1,0,0);"
     "c=((site)a.b,(segment)s,(figure)f,(joint)j,(node)n,(face)q,(site)\"a.b\");s=siteref(fig,\"seg.site\");",
     "v = (1, 2, (3, 4));\ne = ();\nt = xyz(10deg, 0, 0) * trans(1, 2, 3);\nr = R(0, 0, 1) * T(1, 0, 0);\n"
     "c = ((site)a.b, (segment)s, (figure)f, (joint)j, (node)n, (face)q, (site)\"a.b\");\n"
     "s = siteref(fig, \"seg.site\");\n"},
    {"blocks, arrows, connect, declarations",
     "figure   f{segment s{site base->location=trans(0,0,0);psurf=\"s.pss\";attributes=a,b;}"
     "joint j{connect s.base to t.base;type=R(1,0,0);displacement=(90deg);}light l{color=(1,1,1);}"
     "attribute a{rgb=(1,0,0);}constraint c{weight=1;}segment t;}segment f.t->psurf=\"t.pss\";",
     R"(figure f {
    segment s {
        site base->location = trans(0, 0, 0);
        psurf = "s.pss";
        attributes = a, b;
    }
    joint j {
        connect s.base to t.base;
        type = R(1, 0, 0);
        displacement = (90deg);
    }
    light l {
        color = (1, 1, 1);
    }
    attribute a {
        rgb = (1, 0, 0);
    }
    constraint c {
        weight = 1;
    }
    segment t;
}
segment f.t->psurf = "t.pss";
)"},
    {"empty blocks, stray semicolons",
     "figure f { } ;;\ncamera c {};\nx = 1;;",
     "figure f {}\ncamera c {}\nx = 1;\n"},
    {"include and instantiations",
     "include \"a.env\";figure [\"t.fig\"] (50cm, 100cm) a;figure [\"t.fig\"] b {location=trans(1,0,0);}"
     "figure f{posture [\"s.post\"] (10cm) up;postureref [\"r.post\"] relax;}posture [\"s.post\"] f.p;"
     "motiongroup [\"m.mgp\"] ((figure)f, 0sec, 1.5sec) g;figure [\"t.fig\"] () c;",
     R"(include "a.env";
figure ["t.fig"] (50cm, 100cm) a;
figure ["t.fig"] b {
    location = trans(1, 0, 0);
}
figure f {
    posture ["s.post"] (10cm) up;
    postureref ["r.post"] relax;
}
posture ["s.post"] f.p;
motiongroup ["m.mgp"] ((figure)f, 0sec, 1.5sec) g;
figure ["t.fig"] c;
)"},
    {"file headers",
     "figure(height,width){segment x;}",
     "figure (height, width) {\n    segment x;\n}\n"},
    {"posture and motion group files, multi-word motion names",
     "posture{root=a.b;}\nmotiongroup () {motion arm4   arm1{figure=fig;}}",
     "posture {\n    root = a.b;\n}\nmotiongroup {\n    motion arm4 arm1 {\n        figure = fig;\n    }\n}\n"},
    {"blank lines kept once, never at the start of a block",
     "\n\nx = 1;\n\n\n\ny = 2;\nfigure f {\n\n    a = 1;\n\n    b = 2;\n\n}\n\n",
     "x = 1;\n\ny = 2;\nfigure f {\n    a = 1;\n\n    b = 2;\n}\n"},
    {"comments above, at the end of the line, after '{', before '}', at the end of the file",
     "// the file\n\nfigure f {   // the figure\n    x = 1;   /* one */ /* two */\n\n    // before y\n    y = 2;\n"
     "    // closing\n} // after f\n/* last */\n",
     "// the file\n\nfigure f {  // the figure\n    x = 1;  /* one */ /* two */\n\n    // before y\n    y = 2;\n"
     "    // closing\n}  // after f\n/* last */\n"},
    {"block comments keep their lines; CRLF and trailing spaces go",
     "/* a\n   b */\r\nx = 1;   // crlf   \r\n",
     "/* a\n   b */\nx = 1;  // crlf\n"},
    {"a comment from inside a statement goes below the blank line above it",
     "x = 1;\n\ny = (1, // c\n     2);\n",
     "x = 1;\n\n// c\ny = (1, 2);\n"},
    {"a comment before an empty statement goes to the next statement",
     "x = 1;\n// c\n;\ny = 2;\n",
     "x = 1;\n// c\ny = 2;\n"},
    {"a file of comments only; an empty file",
     "// only\n\n// this\n",
     "// only\n\n// this\n"},
    {"long vectors are filled to 100 columns",
     "figure f { segment s { path = (\"spline\", 31, (site)point, (site)pnt0, 0, (site)pnt1, 0.25, (site)pnt2, 0.5, "
     "(site)pnt3, 0.75, (site)pnt4, 1); } }",
     "figure f {\n    segment s {\n"
     "        path = (\"spline\", 31, (site)point, (site)pnt0, 0, (site)pnt1, 0.25, (site)pnt2, 0.5,\n"
     "            (site)pnt3, 0.75, (site)pnt4, 1);\n    }\n}\n"},
    {"a line of exactly 100 columns stays whole",
     "v = (1111111111, 2222222222, 3333333333, 4444444444, 5555555555, 6666666666, 7777777777, 888888888);",
     "v = (1111111111, 2222222222, 3333333333, 4444444444, 5555555555, 6666666666, 7777777777, 888888888);\n"},
    {"one column more is filled; a long call too",
     "v = (1111111111, 2222222222, 3333333333, 4444444444, 5555555555, 6666666666, 7777777777, 8888888888);"
     "t = trans(111111111111111111111111111111cm, 222222222222222222222222222222cm, 333333333333333333333333333333cm);",
     "v = (1111111111, 2222222222, 3333333333, 4444444444, 5555555555, 6666666666, 7777777777,\n    8888888888);\n"
     "t = trans(111111111111111111111111111111cm, 222222222222222222222222222222cm,\n"
     "    333333333333333333333333333333cm);\n"},
};

std::string case_name(const ::testing::TestParamInfo<Case>& param) {
    std::string n;
    for (char c : std::string(param.param.name)) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return n;
}

INSTANTIATE_TEST_SUITE_P(Fmt, Canonical, ::testing::ValuesIn(kCases), case_name);

// Comments written between the words of a statement stand above it, in
// reading order.
TEST(Fmt, CommentsInsideAStatementGoAbove) {
    EXPECT_EQ(fmt_text("x = (1, // one\n     2 /* two */, 3);\nfigure /* name */ f /* brace */ {\n}\n"),
              "// one\n/* two */\nx = (1, 2, 3);\n/* name */\n/* brace */\nfigure f {}\n");
    EXPECT_EQ(fmt_text(""), "");
}

// A tree built by code (as `peabody posture` builds one) without spellings
// prints its numbers in internal units, which read back to the same values.
TEST(Fmt, NumbersWithoutSpellingPrintInInternalUnits) {
    auto p = parse("a = 1; b = 1; c = 1; d = 1;");
    const std::pair<Dim, double> values[] = {
        {Dim::angle_dim(), 0.5235987755982988}, {Dim::distance(), 2.5}, {Dim::time_dim(), 0.25}, {Dim{}, 1e-5}};
    for (size_t i = 0; i < 4; ++i) {
        Expr& e = *p->file.statements[i]->value;
        e.spelling.clear();
        e.dim = values[i].first;
        e.has_unit = !values[i].first.bare();
        e.number = values[i].second;
    }
    const std::string out = print_file(p->file);
    EXPECT_EQ(out, "a = 0.5235987755982988rad;\nb = 2.5cm;\nc = 0.25sec;\nd = 1e-05;\n");
    auto back = parse(out);
    for (size_t i = 0; i < 4; ++i) EXPECT_EQ(back->file.statements[i]->value->number, values[i].second) << i;
}

// ---- every language file in the tree ----

TEST(Fmt, EveryShippedFileKeepsItsTreeAndIsStable) {
    const std::vector<fs::path> files = language_files();
    ASSERT_GE(files.size(), 20u);  // scenes/ holds 27 at the time of writing: the glob found them
    size_t with_comments = 0;
    for (const fs::path& path : files) {
        const std::string original = read_text(path.string());
        auto before = parse(original, path.string());
        ASSERT_FALSE(before->sink.has_errors()) << path << "\n" << before->diagnostics();
        const std::string once = print_file(before->file);
        auto after = parse(once, path.string());
        ASSERT_FALSE(after->sink.has_errors()) << path << "\n" << after->diagnostics() << once;
        EXPECT_TRUE(same_tree(before->file, after->file)) << path << "\n" << once;
        EXPECT_EQ(print_file(after->file), once) << path;
        if (once.find("//") != std::string::npos) ++with_comments;
    }
    // The shipped files are commented; an fmt that dropped comments would pass
    // the tree comparison only if the parser dropped them too.
    EXPECT_GE(with_comments, files.size() / 2);
}

// A copy of scenes/ with every language file formatted inspects as the
// original does, as written and posed at a time within the shots (paths
// aside). In process, through inspect_json (what `peabody inspect --json`
// prints), since each run of the executable costs most of a second; the
// command line is run on the demo shot to show it agrees.
TEST(Fmt, FormattedScenesInspectTheSame) {
    TempDir dir;
    const fs::path copy = dir.path() / "scenes";
    fs::copy(PEABODY_SCENES, copy, fs::copy_options::recursive);
    size_t changed = 0;
    for (const auto& entry : fs::recursive_directory_iterator(copy)) {
        const std::string ext = entry.path().extension().string();
        if (!(ext == ".env" || ext == ".fig" || ext == ".post" || ext == ".mgp")) continue;
        const std::string before = read_text(entry.path().string());
        auto parsed = parse(before, entry.path().string());
        ASSERT_FALSE(parsed->sink.has_errors()) << parsed->diagnostics();
        const std::string after = print_file(parsed->file);
        dir.write(fs::relative(entry.path(), dir.path()).string(), after);
        if (after != before) ++changed;
    }
    EXPECT_GT(changed, 10u);  // the shipped files are not in canonical form: the copy really differs
    const std::string from = fs::path(PEABODY_SCENES).string(), to = copy.string();
    auto inspect = [&](const fs::path& env, std::optional<double> time, std::string* diagnostics) {
        SourceManager sources;
        DiagnosticSink sink;
        LoadOptions options;
        Scene scene = load_scene(env.string(), options, sources, sink);
        *diagnostics = format_diagnostics(sink, sources);
        if (sink.has_errors()) return std::string("errors");
        std::string json =
            inspect_json_of(scene, time ? Animation(scene).state_at(*time) : initial_state(scene)).dump(1);
        for (size_t at = 0; (at = json.find(to, at)) != std::string::npos; at += from.size()) json.replace(at, to.size(), from);
        return json;
    };
    size_t scenes = 0;
    for (const auto& entry : fs::recursive_directory_iterator(PEABODY_SCENES)) {
        if (entry.path().extension() != ".env") continue;
        const fs::path rel = fs::relative(entry.path(), PEABODY_SCENES);
        for (std::optional<double> time : {std::optional<double>{}, std::optional<double>{1.3}}) {
            std::string original_diagnostics, formatted_diagnostics;
            const std::string original = inspect(entry.path(), time, &original_diagnostics);
            const std::string formatted = inspect(copy / rel, time, &formatted_diagnostics);
            ASSERT_NE(original, "errors") << rel << original_diagnostics;
            EXPECT_EQ(formatted, original) << rel << " " << time.has_value();
        }
        ++scenes;
    }
    EXPECT_GE(scenes, 15u);
    for (const std::vector<std::string>& when : {std::vector<std::string>{}, {"--time", "1.3"}}) {
        std::vector<std::string> original{"inspect", "--json", (fs::path(PEABODY_SCENES) / "shot/shot.env").string()};
        std::vector<std::string> formatted{"inspect", "--json", (copy / "shot/shot.env").string()};
        original.insert(original.end(), when.begin(), when.end());
        formatted.insert(formatted.end(), when.begin(), when.end());
        auto a = run_peabody(original);
        auto b = run_peabody(formatted);
        ASSERT_EQ(a.exit_code, 0) << a.err;
        ASSERT_EQ(b.exit_code, 0) << b.err;
        std::string actual = b.out;
        for (size_t at = 0; (at = actual.find(to, at)) != std::string::npos; at += from.size())
            actual.replace(at, to.size(), from);
        EXPECT_EQ(nlohmann::json::parse(actual), nlohmann::json::parse(a.out)) << when.size();
    }
}

// ---- the command line ----

TEST(FmtCli, PrintsToStandardOutput) {
    TempDir dir;
    const std::string file = dir.write("a.env", "x=1;// c\n");
    auto r = run_peabody({"fmt", file});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "x = 1;  // c\n");
    EXPECT_EQ(read_text(file), "x=1;// c\n");  // untouched
}

TEST(FmtCli, CheckNamesAFileNotInCanonicalForm) {
    TempDir dir;
    const std::string messy = dir.write("messy.env", "x=1;\n");
    const std::string clean = dir.write("clean.env", "x = 1;\n");
    auto bad = run_peabody({"fmt", "--check", messy});
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find(messy), std::string::npos) << bad.err;
    EXPECT_TRUE(bad.out.empty()) << bad.out;
    EXPECT_EQ(read_text(messy), "x=1;\n");
    auto good = run_peabody({"fmt", "--check", clean});
    EXPECT_EQ(good.exit_code, 0) << good.err;
    EXPECT_TRUE(good.out.empty() && good.err.empty()) << good.out << good.err;
    // --check writes nothing, so it cannot go with -o or --in-place.
    EXPECT_EQ(run_peabody({"fmt", "--check", "--in-place", messy}).exit_code, 2);
    EXPECT_EQ(run_peabody({"fmt", "--check", "-o", (dir.path() / "o.env").string(), messy}).exit_code, 2);
}

TEST(FmtCli, OutputFile) {
    TempDir dir;
    const std::string in = dir.write("in.env", "figure f{x=1;}\n");
    const std::string out = (dir.path() / "out.env").string();
    auto r = run_peabody({"fmt", in, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(read_text((dir.path() / "out.env").string()), "figure f {\n    x = 1;\n}\n");
    EXPECT_EQ(read_text(in), "figure f{x=1;}\n");
    // No temporary is left beside it.
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
    // A folder that does not exist is created.
    auto missing = run_peabody({"fmt", in, "-o", (dir.path() / "no" / "such" / "out.env").string()});
    EXPECT_EQ(missing.exit_code, 0) << missing.err;
    EXPECT_EQ(read_text((dir.path() / "no" / "such" / "out.env").string()), "figure f {\n    x = 1;\n}\n");
    // One that cannot be (a file in the way): an error, exit 1.
    dir.write("blocker", "a file");
    auto blocked = run_peabody({"fmt", in, "-o", (dir.path() / "blocker" / "out.env").string()});
    EXPECT_EQ(blocked.exit_code, 1);
    EXPECT_EQ(blocked.err, fmt::format("peabody fmt: error: cannot write '{}': cannot create the folder '{}': Not a "
                                       "directory\n",
                                       (dir.path() / "blocker" / "out.env").string(),
                                       (dir.path() / "blocker").string()));
}

TEST(FmtCli, InPlaceRewritesAndKeepsPermissions) {
    TempDir dir;
    const std::string file = dir.write("a.fig", "figure(h){segment s{site b->location=trans(0,h,0);}}\n");
    ::chmod(file.c_str(), 0640);
    auto r = run_peabody({"fmt", "--in-place", file});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const std::string once = read_text(file);
    EXPECT_EQ(once, "figure (h) {\n    segment s {\n        site b->location = trans(0, h, 0);\n    }\n}\n");
    struct stat st {};
    ASSERT_EQ(::stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0640u);
    EXPECT_EQ(run_peabody({"fmt", "--check", file}).exit_code, 0);
    // Through a symbolic link the file it names is rewritten; the link stays.
    dir.write("b.env", "y=2;\n");
    fs::create_symlink(dir.path() / "b.env", dir.path() / "link.env");
    ASSERT_EQ(run_peabody({"fmt", "--in-place", (dir.path() / "link.env").string()}).exit_code, 0);
    EXPECT_TRUE(fs::is_symlink(dir.path() / "link.env"));
    EXPECT_EQ(read_text((dir.path() / "b.env").string()), "y = 2;\n");
}

TEST(FmtCli, SyntaxErrorWritesNothing) {
    TempDir dir;
    const std::string text = "figure f {\n    location = trans(0,0,0)\n}\n";
    const std::string file = dir.write("bad.env", text);
    const std::string out = (dir.path() / "out.env").string();
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{}, {"-o", out}, {"--in-place"}, {"--check"}}) {
        std::vector<std::string> args{"fmt", file};
        args.insert(args.end(), extra.begin(), extra.end());
        auto r = run_peabody(args);
        EXPECT_EQ(r.exit_code, 2) << extra.size();
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_NE(r.err.find(file + ":3:1: error: expected ';' after the assignment, found '}'\n}\n^\n"),
                  std::string::npos)
            << r.err;
    }
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(read_text(file), text);
    // fmt reads only the file given: a missing include is not its business,
    // but a missing file is.
    const std::string inc = dir.write("inc.env", "include \"nowhere.env\";\n");
    EXPECT_EQ(run_peabody({"fmt", inc}).exit_code, 0);
    auto none = run_peabody({"fmt", (dir.path() / "none.env").string()});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_NE(none.err.find("cannot read"), std::string::npos) << none.err;
}
