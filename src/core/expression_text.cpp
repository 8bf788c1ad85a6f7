#include "core/expression_text.h"

#include "core/evaluate.h"
#include "core/parser.h"

namespace peabody {

std::optional<Transform> evaluate_transform_text(const std::string& origin, const std::string& text,
                                                 SourceManager& sources, DiagnosticSink& sink) {
    const uint32_t file = sources.add_file(origin, text);
    const uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, SourceLoc{});
    const size_t errors = sink.error_count();
    ExprPtr expr = parse_expression(text, inclusion, sink);
    if (!expr || sink.error_count() != errors) return std::nullopt;
    try {
        Evaluator eval(sink);
        Scope scope;
        return to_transform(eval.eval(*expr, scope));
    } catch (const EvalError& e) {
        sink.error(e.loc.valid() ? e.loc : expr_start(*expr), e.message);
    }
    return std::nullopt;
}

}  // namespace peabody
