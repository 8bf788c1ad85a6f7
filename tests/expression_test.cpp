// Expressions: precedence of Figure A.3, units (A.2.2), type errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/evaluate.h"
#include "core/parser.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::matrix_near;

namespace {

constexpr double kDeg = kPi / 180.0;

struct Evaluated {
    SourceManager sources;
    DiagnosticSink sink;
    std::optional<Value> value;
    std::string error;  // "line:col: message" of an evaluation error
};

// Evaluates `text` as the right-hand side of an assignment.
std::unique_ptr<Evaluated> eval(const std::string& text) {
    auto r = std::make_unique<Evaluated>();
    uint32_t file = r->sources.add_file("expr.env", "v = " + text + ";");
    uint32_t inc = r->sources.add_inclusion(file, InclusionKind::Root, {});
    ParsedFile parsed = parse_file(r->sources.file(file).text, inc, r->sink);
    if (r->sink.has_errors() || parsed.statements.empty()) {
        r->error = "parse error";
        return r;
    }
    Evaluator evaluator(r->sink);
    Scope scope;
    try {
        r->value = evaluator.eval(*parsed.statements[0]->value, scope);
    } catch (const EvalError& e) {
        LineCol lc = r->sources.line_col(e.loc);
        r->error = std::to_string(lc.line) + ":" + std::to_string(lc.col) + ": " + e.message;
    }
    return r;
}

double number(const std::string& text) {
    auto r = eval(text);
    EXPECT_TRUE(r->value) << text << ": " << r->error;
    if (!r->value) return NAN;
    EXPECT_EQ(r->value->kind, ValueKind::Number) << text;
    return r->value->number;
}

std::string error_of(const std::string& text) { return eval(text)->error; }

}  // namespace

TEST(Precedence, UnaryMinusBindsTighterThanPower) {
    // docs/conventions.md "Expressions": taken literally, -2^2 is (-2)^2 = 4.
    EXPECT_DOUBLE_EQ(number("-2^2"), 4);
    EXPECT_DOUBLE_EQ(number("-(2^2)"), -4);
    EXPECT_DOUBLE_EQ(number("2^-2"), 0.25);
}

TEST(Precedence, PowerIsRightAssociative) { EXPECT_DOUBLE_EQ(number("2^3^2"), 512); }

TEST(Precedence, OrderOfFigureA3) {
    EXPECT_DOUBLE_EQ(number("1 + 2 * 3 ^ 2"), 19);
    EXPECT_DOUBLE_EQ(number("2 * 3 + 4"), 10);
    EXPECT_DOUBLE_EQ(number("2 + 3 * 4"), 14);
    EXPECT_DOUBLE_EQ(number("(2 + 3) * 4"), 20);
    EXPECT_DOUBLE_EQ(number("10 - 2 - 3"), 5);  // left-associative
    EXPECT_DOUBLE_EQ(number("8 / 4 / 2"), 1);
    EXPECT_DOUBLE_EQ(number("2 * -3"), -6);
    EXPECT_DOUBLE_EQ(number("12 / 2 ^ 2"), 3);
    EXPECT_DOUBLE_EQ(number("1 - 2 + 3"), 2);
}

TEST(Numbers, Literals) {
    EXPECT_DOUBLE_EQ(number(".5 + 1"), 1.5);
    EXPECT_DOUBLE_EQ(number("7"), 7);
    EXPECT_DOUBLE_EQ(number("1.5e2"), 150);
    EXPECT_DOUBLE_EQ(number("2E-1"), 0.2);
}

TEST(Units, DistancesInCentimetres) {
    EXPECT_DOUBLE_EQ(number("1m"), 100);
    EXPECT_DOUBLE_EQ(number("10mm"), 1);
    EXPECT_DOUBLE_EQ(number("1in"), 2.54);
    EXPECT_DOUBLE_EQ(number("1ft"), 30.48);
    EXPECT_DOUBLE_EQ(number("1yd"), 91.44);
    EXPECT_DOUBLE_EQ(number("1.5e-3m"), 0.15);
}

TEST(Units, AnglesInRadiansTimesInSeconds) {
    EXPECT_DOUBLE_EQ(number("180deg"), kPi);
    EXPECT_DOUBLE_EQ(number("2rad"), 2);
    EXPECT_DOUBLE_EQ(number("500ms"), 0.5);
    EXPECT_DOUBLE_EQ(number("2s"), 2);
    EXPECT_DOUBLE_EQ(number("1.5sec"), 1.5);
}

TEST(Units, BareNumbersTakeTheDefaultUnitOfTheOtherOperand) {
    EXPECT_NEAR(number("90deg + 10"), 100 * kDeg, 1e-12);
    EXPECT_DOUBLE_EQ(number("10cm + 5"), 15);
    EXPECT_DOUBLE_EQ(number("2 * 3cm"), 6);
    auto r = eval("10cm / 5cm");
    ASSERT_TRUE(r->value);
    EXPECT_TRUE(r->value->dim.bare());
    EXPECT_DOUBLE_EQ(r->value->number, 2);
}

TEST(Units, SuffixBindsToTheLiteral) {
    // docs/conventions.md "Lexical conventions": 11/24sec is 11 divided by
    // 24 seconds, not a time.
    auto r = eval("11/24sec");
    ASSERT_TRUE(r->value);
    EXPECT_EQ(r->value->dim, (Dim{0, 0, -1}));
    EXPECT_THROW(to_time(*r->value), EvalError);
    EXPECT_NEAR(to_time(*eval("11sec/24")->value), 11.0 / 24.0, 1e-12);
}

TEST(Units, BareNumberInPlace) {
    EXPECT_DOUBLE_EQ(to_angle(*eval("90")->value), 90 * kDeg);
    EXPECT_DOUBLE_EQ(to_distance(*eval("90")->value), 90);
    EXPECT_DOUBLE_EQ(to_time(*eval("2")->value), 2);
    // (0deg) and 0deg alike where one value is expected (docs/conventions.md
    // "Names and fields").
    EXPECT_DOUBLE_EQ(to_angle(*eval("(30deg)")->value), 30 * kDeg);
}

TEST(Transforms, BuiltinsTakeDefaultUnits) {
    auto r = eval("trans(1m, 2, 3in)");
    ASSERT_TRUE(r->value);
    EXPECT_TRUE(matrix_near(r->value->matrix, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 100, 2, 7.62, 1}));
    auto x = eval("xyz(90, 0rad, 0)");
    ASSERT_TRUE(x->value);
    EXPECT_TRUE(matrix_near(x->value->matrix, {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1}));
}

TEST(Transforms, MultiplyInvertAndRepeat) {
    auto r = eval("trans(1,2,3)^-1 * trans(1,2,3)");
    ASSERT_TRUE(r->value);
    EXPECT_TRUE(matrix_near(r->value->matrix, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    auto p = eval("xyz(0,0,30deg)^3");
    ASSERT_TRUE(p->value);
    EXPECT_TRUE(matrix_near(p->value->matrix, {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    auto q = eval("(xyz(90deg,0,0) * trans(0,100cm,0))");
    ASSERT_TRUE(q->value);
    EXPECT_TRUE(matrix_near(q->value->matrix, {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 100, 0, 1}));
}

TEST(Vectors, AnyValues) {
    auto r = eval("(1, \"two\", (3cm, 4), trans(0,0,0))");
    ASSERT_TRUE(r->value);
    ASSERT_EQ(r->value->kind, ValueKind::Vector);
    ASSERT_EQ(r->value->items.size(), 4u);
    EXPECT_EQ(r->value->items[1].text, "two");
    EXPECT_EQ(r->value->items[2].items.size(), 2u);
    EXPECT_EQ(r->value->items[3].kind, ValueKind::Matrix);
    auto s = eval("(1, 2, 3) * 2 + (1, 1, 1)");
    ASSERT_TRUE(s->value);
    EXPECT_DOUBLE_EQ(s->value->items[2].number, 7);
}

TEST(Casts, ReferencesAndBuiltins) {
    auto r = eval("(site)hand.paths.point");
    ASSERT_TRUE(r->value);
    EXPECT_EQ(r->value->kind, ValueKind::Reference);
    EXPECT_EQ(r->value->ref.kind, CastKind::Site);
    EXPECT_EQ(r->value->ref.str(), "hand.paths.point");
    auto j = eval("jointref(\"chain\", ''joint4'')");
    ASSERT_TRUE(j->value) << j->error;
    EXPECT_EQ(j->value->ref.kind, CastKind::Joint);
    EXPECT_EQ(j->value->ref.str(), "chain.joint4");
    auto s = eval("siteref((figure)fred, \"arm.base\")");
    ASSERT_TRUE(s->value) << s->error;
    EXPECT_EQ(s->value->ref.str(), "fred.arm.base");
    auto t = eval("R(0,0,1) * R(0,1,0) * T(-1,0,0)");
    ASSERT_TRUE(t->value);
    ASSERT_EQ(t->value->primitives.size(), 3u);
    EXPECT_TRUE(t->value->primitives[2].translation);
    EXPECT_EQ(t->value->primitives[2].sign, -1);
}

TEST(TypeErrors, HavePositionsAndPlainMessages) {
    EXPECT_EQ(error_of("\"a\" * trans(0,0,0)"), "1:9: cannot multiply a string by a transform");
    EXPECT_EQ(error_of("1deg + 1cm"), "1:10: cannot add an angle and a distance");
    EXPECT_EQ(error_of("1cm - 1sec"), "1:9: cannot subtract a time from a distance");
    EXPECT_EQ(error_of("2 * trans(0,0,0)"), "1:7: cannot multiply a number by a transform");
    EXPECT_EQ(error_of("1 / 0"), "1:7: division by zero");
    EXPECT_EQ(error_of("trans(1,2,3)^0.5"), "1:17: a transform can only be raised to a whole number power, not 0.5");
    // Whole but out of range: said so, with the number as written.
    EXPECT_EQ(error_of("trans(1,0,0)^2147483647"),
              "1:17: a transform's power must be from -1000000000 to 1000000000, not 2147483647");
    EXPECT_EQ(error_of("trans(1,0,0)^-1000000001"),
              "1:17: a transform's power must be from -1000000000 to 1000000000, not -1000000001");
    EXPECT_EQ(error_of("xyz(1cm, 0, 0)"), "1:9: expected an angle, found a distance");
    EXPECT_EQ(error_of("trans(1, 2)"), "1:5: trans takes 3 distances, but 2 were given");
    EXPECT_EQ(error_of("R(1,1,0)"), "1:5: R needs a coordinate axis of unit length such as (1,0,0) or (0,-1,0)");
    EXPECT_EQ(error_of("foo(1)"), "1:5: unknown function 'foo' (known: trans xyz R T siteref segmentref jointref)");
    EXPECT_EQ(error_of("-\"x\""), "1:5: cannot negate a string");
    EXPECT_EQ(error_of("(1,2) + (1,2,3)"), "1:11: cannot add vectors of 2 and 3 values");
    EXPECT_EQ(error_of("(trans(0,0,0)^0)^-1 * trans(1,0,0)^(1cm)"), "1:39: a transform can only be raised to a whole number power, not 1cm");
}

TEST(Variables, UseBeforeAssignmentWarns) {
    auto r = eval("undefined_thing + 1");
    ASSERT_TRUE(r->value);
    EXPECT_DOUBLE_EQ(r->value->number, 1);
    ASSERT_EQ(r->sink.warning_count(), 1u);
    EXPECT_EQ(r->sink.diagnostics()[0].message, "variable 'undefined_thing' is used before it is assigned a value; taken as 0");
}
