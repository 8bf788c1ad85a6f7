#include "core/loader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "core/evaluate.h"
#include "core/parser.h"
#include "core/suggest.h"

namespace peabody {

bool is_keyword(std::string_view word) {
    // Table A.1 (without the scan's "sterture" and the doubled "texture"),
    // plus the words the grammar itself uses.
    static constexpr std::array<std::string_view, 81> kKeywords{
        "R", "T", "ambient", "archive", "asurf", "attribute", "attributes", "blur", "concentration", "connect",
        "constraint", "damp", "density", "diffuse", "displacement", "dullness", "edge", "face", "figure",
        "globalforce", "globalmoment", "glossiness", "hsv", "include", "inertia", "intensity", "joint", "light",
        "llimit", "local", "localforce", "localmoment", "location", "mass", "maxtrans", "mintrans", "moment", "node",
        "nstrength", "patch", "path", "pstrength", "psurf", "quat", "radius", "refraction", "rest", "rgb", "root",
        "scale", "segment", "shademode", "site", "specular", "sphere", "stiff", "stiffness", "texture", "to",
        "tolerance", "trans", "transexp", "transparency", "type", "ulimit", "vrpd", "xyz",
        // Used by the grammar though missing from the table.
        "motion", "motiongroup", "posture", "postureref", "siteref", "segmentref", "jointref",
        "color", "startjoint", "velocitycontrol", "starttime", "duration", "off", "data",
    };
    return std::find(kKeywords.begin(), kKeywords.end(), word) != kKeywords.end();
}

namespace {

// Fields of each construct. Words after the first group are Table A.1 words
// the language accepts and keeps (ExtraFields) without peabody using them;
// each such field warns where it is written (docs/language.md lists them).
struct FieldSet {
    std::vector<std::string_view> used;
    std::vector<std::string_view> kept;
    // Set when no field of the construct has any effect: why, for the warning
    // every one of its fields then gets.
    std::string_view inert = {};
    bool has(std::string_view f) const {
        return std::find(used.begin(), used.end(), f) != used.end() ||
               std::find(kept.begin(), kept.end(), f) != kept.end();
    }
    bool keeps(std::string_view f) const { return std::find(kept.begin(), kept.end(), f) != kept.end(); }
};

const FieldSet kFigureFields{{"archive", "root", "location"}, {}};
const FieldSet kSegmentFields{{"psurf", "attribute", "attributes", "path"},
                              {"mass", "inertia", "density", "moment", "localforce", "localmoment", "globalforce",
                               "globalmoment"}};
const FieldSet kLightFields{{"psurf", "attribute", "attributes", "path", "color", "ambient"},
                            {"mass", "inertia", "density", "moment", "localforce", "localmoment", "globalforce",
                             "globalmoment", "intensity"}};
const FieldSet kSiteFields{{"location"}, {}};
const FieldSet kJointFields{{"type", "displacement", "ulimit", "llimit"},
                            {"stiffness", "stiff", "damp", "rest", "tolerance", "maxtrans", "mintrans"}};
const FieldSet kAttributeFields{{"ambient", "diffuse", "specular", "glossiness", "rgb"},
                                {"asurf", "blur", "concentration", "dullness", "hsv", "intensity", "nstrength",
                                 "pstrength", "refraction", "shademode", "texture", "transexp", "transparency"}};
const FieldSet kCameraFields{{"location", "fov", "vrpd", "window"}, {}};
const FieldSet kConstraintFields{
    {"type", "end", "goal", "startjoint", "weight"}, {"tolerance"}, "peabody does not solve constraints"};
// A.3.11: the fields of a motion, in the order they must appear.
const std::vector<std::string_view> kMotionFieldOrder{"figure",          "type", "starttime", "duration", "off",
                                                      "velocitycontrol", "data"};
const FieldSet kMotionFields{kMotionFieldOrder, {}};

const std::vector<std::string_view> kMotionTypes{"joint", "figure",      "camera",  "light",
                                                 "path",  "figure path", "command", "hand control"};
const std::vector<std::string_view> kVelocityControls{"constant", "accelerate", "decelerate", "ease in/ease out"};

std::string did_you_mean(std::string_view word, const FieldSet& fields) {
    std::vector<std::string_view> all = fields.used;
    all.insert(all.end(), fields.kept.begin(), fields.kept.end());
    return peabody::did_you_mean(word, all);
}

std::string join(const std::vector<std::string_view>& words, std::string_view sep) {
    std::string s;
    for (size_t i = 0; i < words.size(); ++i) {
        if (i) s += sep;
        s += words[i];
    }
    return s;
}

[[noreturn]] void fail(SourceLoc loc, std::string message) { throw EvalError{loc, std::move(message)}; }

enum class Where { Top, Figure, Segment, Site, Joint, Attribute, Constraint, Motion, MotionGroup, Camera };

// Where an attribute lives: top level, a figure, or a segment.
struct AttrSlot {
    int fig = -1, seg = -1;
    size_t index = 0;
};

struct Ctx {
    Where where = Where::Top;
    int fig = -1, seg = -1;
    size_t site = 0, joint = 0, constraint = 0, motion = 0, camera = 0;
    AttrSlot attr;
    bool light = false;    // the segment block is a light block
    bool posture = false;  // inside a posture body
    std::string group = "default";
    std::string dir;  // folder that relative file names start from
    Scope* scope = nullptr;
};

class Loader {
public:
    Loader(Scene& scene, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink)
        : scene_(scene),
          options_(options),
          files_(options.files ? *options.files : disk_),
          sources_(sources),
          sink_(sink),
          eval_(sink, options.limits.vector_values) {}

    void run_root(const std::string& path, std::optional<std::string> text) {
        std::string body;
        if (text) {
            body = std::move(*text);
        } else {
            auto read = files_.read(path, options_.limits.file_bytes);
            if (auto* err = std::get_if<FileReadError>(&read)) {
                sink_.file_error(path, fmt::format("cannot read '{}': {}", path, err->message));
                return;
            }
            body = std::move(std::get<std::string>(read));
        }
        uint32_t file = sources_.add_file(path, std::move(body));
        uint32_t inclusion = sources_.add_inclusion(file, InclusionKind::Root, SourceLoc{});
        ParsedFile parsed = parse_file(sources_.file(file).text, inclusion, sink_, options_.limits);
        stack_.push_back(files_.identity(path));
        display_stack_.push_back(path);
        Ctx ctx;
        ctx.dir = folder_of(path);
        ctx.scope = &globals_;
        if (options_.file_on_its_own) {
            for (const StmtPtr& s : parsed.statements)
                if (s->kind == StmtKind::FileHeader) {
                    const BlockKind kind = s->block;
                    run_on_its_own(OpenedFile{std::move(parsed), path}, kind, ctx);
                    return;
                }
        }
        exec_all(parsed.statements, ctx);
    }

private:
    // ---- files ----

    struct OpenedFile {
        ParsedFile parsed;
        std::string path;
    };

    // Finds, reads and parses a file named at `named_at`; pushes it on the
    // nesting stack (the caller pops). nullopt after reporting an error.
    std::optional<OpenedFile> open_file(const std::string& name, SourceLoc named_at, const Ctx& ctx, InclusionKind kind,
                                        const char* what) {
        std::vector<std::string> tried;
        std::optional<std::string> path = find_file(files_, name, ctx.dir, options_.search, &tried);
        if (!path) {
            sink_.error(named_at, not_found_message(what, name, tried));
            return std::nullopt;
        }
        std::string id = files_.identity(*path);
        auto cycle = std::find(stack_.begin(), stack_.end(), id);
        if (cycle != stack_.end()) {
            std::string chain;
            for (auto it = cycle; it != stack_.end(); ++it)
                chain += display_stack_[static_cast<size_t>(it - stack_.begin())] + " -> ";
            sink_.error(named_at, fmt::format("{} cycle: {}{}", what, chain, *path));
            return std::nullopt;
        }
        if (static_cast<int>(stack_.size()) > kMaxFileNesting) {
            std::string chain;
            for (const std::string& p : display_stack_) chain += p + " -> ";
            sink_.error(named_at, fmt::format("files nested more than {} levels deep: {}{}", kMaxFileNesting, chain, *path));
            return std::nullopt;
        }
        if (++files_read_ > options_.limits.files_read) {
            sink_.error(named_at, fmt::format("more than {} files read (the limit files-read); is a file included "
                                              "over and over?",
                                              options_.limits.files_read));
            return std::nullopt;
        }
        auto read = files_.read(*path, options_.limits.file_bytes);
        if (auto* err = std::get_if<FileReadError>(&read)) {
            sink_.error(named_at, fmt::format("cannot read '{}': {}", *path, err->message));
            return std::nullopt;
        }
        uint32_t file = sources_.add_file(*path, std::move(std::get<std::string>(read)));
        uint32_t inclusion = sources_.add_inclusion(file, kind, named_at);
        OpenedFile opened{parse_file(sources_.file(file).text, inclusion, sink_, options_.limits), *path};
        stack_.push_back(id);
        display_stack_.push_back(*path);
        return opened;
    }

    void close_file() {
        stack_.pop_back();
        display_stack_.pop_back();
    }

    // A figure, posture or motion group file as the root (LoadOptions::
    // file_on_its_own): its block read as an instantiation would read it,
    // with no value for its parameters, under a name taken from the file.
    void run_on_its_own(const OpenedFile& file, BlockKind kind, const Ctx& ctx) {
        scene_.on_its_own = true;
        const std::string name = std::filesystem::path(file.path).stem().string();
        Scope scope;
        scope.parent = ctx.scope;
        Ctx file_ctx;
        file_ctx.dir = ctx.dir;
        file_ctx.scope = &scope;
        try {
            const Stmt* header = file_block(file, kind, SourceLoc{}, file_ctx);
            for (size_t i = 0; i < header->params.size(); ++i)
                scope.variables[parameter_name(*header, i)] = unbound_value(header->param_locs[i]);
            switch (kind) {
                case BlockKind::Figure:
                    file_ctx.where = Where::Figure;
                    file_ctx.fig = figure_index(name, header->loc);
                    fig(file_ctx.fig).figure_file = file.path;
                    exec_all(header->body, file_ctx);
                    break;
                case BlockKind::Posture: {
                    // The statements are checked in a figure of their own,
                    // which is then dropped: what they name (segments,
                    // joints, sites) is the reading figure's, not theirs.
                    file_ctx.where = Where::Figure;
                    file_ctx.posture = true;
                    file_ctx.fig = figure_index(name, header->loc);
                    exec_all(header->body, file_ctx);
                    scene_.figures.clear();
                    scene_.figure_index.clear();
                    std::erase_if(scene_.constraints, [&](const Constraint& c) { return c.figure == name; });
                    break;
                }
                case BlockKind::MotionGroup:
                    record_group(MotionGroup{name, file.path, {}, header->loc});
                    file_ctx.where = Where::MotionGroup;
                    file_ctx.group = name;
                    exec_all(header->body, file_ctx);
                    break;
                default: break;
            }
        } catch (const EvalError& e) {
            sink_.error(e.loc, e.message);
        }
    }

    // ---- statements ----

    void exec_all(const std::vector<StmtPtr>& statements, Ctx& ctx) {
        for (const StmtPtr& s : statements) exec(*s, ctx);
    }

    void exec(const Stmt& s, Ctx& ctx) {
        try {
            switch (s.kind) {
                case StmtKind::Assign: exec_assign(s, ctx); break;
                case StmtKind::Block:
                case StmtKind::Arrow: exec_block(s, ctx); break;
                case StmtKind::Connect: exec_connect(s, ctx); break;
                case StmtKind::Include: exec_include(s, ctx); break;
                case StmtKind::Instantiate: exec_instantiate(s, ctx); break;
                case StmtKind::FileHeader:
                    fail(s.loc, fmt::format("a {0} without a name belongs in a {0} file; read it with "
                                            "{0} [\"file\"] NAME;",
                                            block_kind_name(s.block)));
            }
        } catch (const EvalError& e) {
            sink_.error(e.loc, e.message);
        } catch (const UnboundValue&) {
            // It uses a parameter of a file checked on its own: nothing to
            // check, and the field keeps its value.
        }
    }

    const FieldSet* fields_of(const Ctx& ctx) const {
        switch (ctx.where) {
            case Where::Figure: return &kFigureFields;
            case Where::Segment: return ctx.light ? &kLightFields : &kSegmentFields;
            case Where::Site: return &kSiteFields;
            case Where::Joint: return &kJointFields;
            case Where::Attribute: return &kAttributeFields;
            case Where::Constraint: return &kConstraintFields;
            case Where::Motion: return &kMotionFields;
            case Where::Camera: return &kCameraFields;
            case Where::Top:
            case Where::MotionGroup: return nullptr;
        }
        return nullptr;
    }

    static const char* where_name(const Ctx& ctx) {
        switch (ctx.where) {
            case Where::Top: return "the top level";
            case Where::Figure: return ctx.posture ? "a posture" : "a figure";
            case Where::Segment: return ctx.light ? "a light" : "a segment";
            case Where::Site: return "a site";
            case Where::Joint: return "a joint";
            case Where::Attribute: return "an attribute";
            case Where::Constraint: return "a constraint";
            case Where::Motion: return "a motion";
            case Where::MotionGroup: return "a motion group";
            case Where::Camera: return "a camera";
        }
        return "?";
    }

    void exec_assign(const Stmt& s, Ctx& ctx) {
        const FieldSet* fields = fields_of(ctx);
        if (fields && fields->has(s.field)) {
            set_field(ctx, s.field, s.field_loc, s);
            warn_if_no_effect(*fields, s.field, s.field_loc);
            return;
        }
        if (is_keyword(s.field)) {
            if (!fields) fail(s.field_loc, fmt::format("'{}' is a keyword and cannot name a variable", s.field));
            fail(s.field_loc, fmt::format("'{}' is not a field of {}{}", s.field, where_name(ctx), did_you_mean(s.field, *fields)));
        }
        // Anything else is a variable (A.2.1), but a near miss of a field is
        // far more likely a typo than a new variable.
        if (fields && !ctx.scope->find(s.field)) {
            std::string hint = did_you_mean(s.field, *fields);
            if (!hint.empty())
                sink_.warning(s.field_loc, fmt::format("'{}' is not a field of {}; it is assigned as a variable{}",
                                                       s.field, where_name(ctx), hint));
        }
        try {
            ctx.scope->assign(s.field, eval_.eval(*s.value, *ctx.scope));
        } catch (const UnboundValue& u) {
            // Computed from a parameter without a value: none either, so
            // that using it is not "used before it is assigned".
            ctx.scope->assign(s.field, unbound_value(u.loc));
        }
    }

    void check_name(const QualifiedName& n, const char* what) {
        for (size_t i = 0; i < n.parts.size(); ++i)
            if (is_keyword(n.parts[i]))
                fail(n.locs[i], fmt::format("'{}' is a keyword and cannot name a {}", n.parts[i], what));
    }

    int figure_index(const std::string& name, SourceLoc loc) {
        scene_.figure(name, loc);
        return static_cast<int>(scene_.figure_index.at(name));
    }
    Figure& fig(int i) { return scene_.figures[static_cast<size_t>(i)]; }
    Segment& seg(int f, int s) { return fig(f).segments[static_cast<size_t>(s)]; }
    int segment_index(int f, const std::string& name, SourceLoc loc) {
        fig(f).segment(name, loc);
        return static_cast<int>(fig(f).segment_index.at(name));
    }

    // The figure a qualified name belongs to, taking `own` trailing parts as
    // the construct's own name: inside a figure block the figure part may be
    // left out (or must match); at top level it is required.
    int owner_figure(const QualifiedName& n, size_t own, const Ctx& ctx, const char* what) {
        if (ctx.fig >= 0) {
            if (n.parts.size() == own) return ctx.fig;
            if (n.parts.size() == own + 1) {
                if (n.parts[0] != fig(ctx.fig).name)
                    fail(n.locs[0], fmt::format("{} '{}' names figure '{}' inside figure '{}'", what, n.str(),
                                                n.parts[0], fig(ctx.fig).name));
                return ctx.fig;
            }
        } else if (n.parts.size() == own + 1) {
            return figure_index(n.parts[0], n.locs[0]);
        }
        fail(n.loc(), fmt::format("a {} {} is named {}, not '{}'", what,
                                  ctx.fig >= 0 ? "inside a figure block" : "at top level",
                                  qualified_form(what, ctx.fig >= 0), n.str()));
    }

    static std::string qualified_form(const char* what, bool in_figure) {
        std::string_view w(what);
        if (w == "segment" || w == "light") return in_figure ? "SEGMENT" : "FIGURE.SEGMENT";
        if (w == "site") return in_figure ? "SEGMENT.SITE" : "FIGURE.SEGMENT.SITE";
        if (w == "joint") return in_figure ? "JOINT" : "FIGURE.JOINT";
        return in_figure ? "NAME" : "FIGURE.NAME";
    }

    void exec_block(const Stmt& s, Ctx& ctx) {
        const char* what = block_kind_name(s.block);
        check_name(s.name, what);
        Ctx inner = ctx;
        auto nested_in = [&](std::initializer_list<Where> allowed) {
            if (std::find(allowed.begin(), allowed.end(), ctx.where) == allowed.end())
                fail(s.loc, fmt::format("a {} cannot be declared inside {}", what, where_name(ctx)));
        };
        switch (s.block) {
            case BlockKind::Figure:
                nested_in({Where::Top});
                if (s.name.parts.size() != 1)
                    fail(s.name.loc(), fmt::format("figure name '{}' must be a single name", s.name.str()));
                inner.where = Where::Figure;
                inner.fig = figure_index(s.name.parts[0], s.name.loc());
                break;
            case BlockKind::Segment:
            case BlockKind::Light: {
                nested_in({Where::Top, Where::Figure});
                inner.where = Where::Segment;
                inner.fig = owner_figure(s.name, 1, ctx, what);
                inner.seg = segment_index(inner.fig, s.name.parts.back(), s.name.locs.back());
                inner.light = s.block == BlockKind::Light;
                if (inner.light) seg(inner.fig, inner.seg).is_light = true;
                break;
            }
            case BlockKind::Site: {
                nested_in({Where::Top, Where::Figure, Where::Segment});
                const auto& p = s.name.parts;
                if (ctx.where == Where::Segment) {
                    bool own = p.size() == 1 || (p.size() == 2 && p[0] == seg(ctx.fig, ctx.seg).name) ||
                               (p.size() == 3 && p[0] == fig(ctx.fig).name && p[1] == seg(ctx.fig, ctx.seg).name);
                    if (!own)
                        fail(s.name.loc(), fmt::format("site '{}' inside segment '{}' must be a site of that segment",
                                                       s.name.str(), seg(ctx.fig, ctx.seg).name));
                } else {
                    if (p.size() >= 2 && p[p.size() - 2] == "world")
                        fail(s.name.loc(), "the sites of the world cannot be declared; world.base is fixed at the origin");
                    inner.fig = owner_figure(s.name, 2, ctx, what);
                    inner.seg = segment_index(inner.fig, p[p.size() - 2], s.name.locs[p.size() - 2]);
                }
                inner.where = Where::Site;
                Segment& sg = seg(inner.fig, inner.seg);
                sg.site(p.back(), s.name.locs.back());
                inner.site = sg.site_index.at(p.back());
                break;
            }
            case BlockKind::Joint: {
                nested_in({Where::Top, Where::Figure});
                inner.where = Where::Joint;
                inner.fig = owner_figure(s.name, 1, ctx, what);
                Figure& f = fig(inner.fig);
                f.joint(s.name.parts.back(), s.name.locs.back());
                inner.joint = f.joint_index.at(s.name.parts.back());
                break;
            }
            case BlockKind::Attribute: {
                nested_in({Where::Top, Where::Figure, Where::Segment});
                inner.where = Where::Attribute;
                inner.attr = attribute_slot(s.name, ctx);
                break;
            }
            case BlockKind::Constraint: {
                nested_in({Where::Top, Where::Figure});
                inner.where = Where::Constraint;
                std::string figure_name;
                if (ctx.fig >= 0 || s.name.parts.size() == 2)
                    figure_name = fig(owner_figure(s.name, 1, ctx, what)).name;
                else if (s.name.parts.size() != 1)
                    fail(s.name.loc(), fmt::format("constraint name '{}' has too many parts", s.name.str()));
                inner.constraint = constraint_slot(figure_name, s.name.parts.back(), s.loc);
                break;
            }
            case BlockKind::Motion: {
                if (ctx.where != Where::Top && ctx.where != Where::MotionGroup)
                    fail(s.loc, "a motion must be declared at top level or inside a motiongroup (A.3.11)");
                if (s.name.parts.size() != 1)
                    fail(s.name.loc(), fmt::format("motion name '{}' must be a single name", s.name.str()));
                inner.where = Where::Motion;
                inner.motion = motion_slot(ctx.where == Where::Top ? std::string("default") : ctx.group,
                                           s.name.parts[0], s.loc);
                break;
            }
            case BlockKind::MotionGroup: {
                nested_in({Where::Top});
                if (s.name.parts.size() != 1)
                    fail(s.name.loc(), fmt::format("motion group name '{}' must be a single name", s.name.str()));
                inner.where = Where::MotionGroup;
                inner.group = s.name.parts[0];
                record_group(MotionGroup{s.name.parts[0], {}, {}, s.loc});
                break;
            }
            case BlockKind::Posture:
                // An inline posture block: applied like a posture file's body.
                nested_in({Where::Figure});
                if (s.kind == StmtKind::Arrow) fail(s.loc, "a posture has no fields to set with '->'");
                record_posture(ctx.fig, PostureRecord{s.name.str(), {}, {}, true, s.loc});
                inner.posture = true;
                inner.where = Where::Figure;
                break;
            case BlockKind::PostureRef:
                fail(s.loc, "a postureref names a posture file: postureref [\"file.post\"] NAME;");
            case BlockKind::Camera: {
                nested_in({Where::Top});
                if (s.name.parts.size() != 1)
                    fail(s.name.loc(), fmt::format("camera name '{}' must be a single name", s.name.str()));
                inner.where = Where::Camera;
                inner.camera = camera_slot(s.name.parts[0], s.name.loc());
                break;
            }
        }
        if (s.kind == StmtKind::Arrow) {
            const FieldSet* fields = fields_of(inner);
            if (!fields || !fields->has(s.field))
                fail(s.field_loc, fmt::format("'{}' is not a field of {}{}", s.field, where_name(inner),
                                              fields ? did_you_mean(s.field, *fields) : std::string()));
            set_field(inner, s.field, s.field_loc, s);
            warn_if_no_effect(*fields, s.field, s.field_loc);
            return;
        }
        exec_all(s.body, inner);
    }

    AttrSlot attribute_slot(const QualifiedName& n, const Ctx& ctx) {
        AttrSlot slot;
        const auto& p = n.parts;
        if (ctx.where == Where::Segment) {
            if (p.size() != 1) fail(n.loc(), "an attribute inside a segment block takes a single name");
            slot.fig = ctx.fig;
            slot.seg = ctx.seg;
        } else if (ctx.where == Where::Figure) {
            if (p.size() > 2) fail(n.loc(), fmt::format("attribute name '{}' has too many parts", n.str()));
            slot.fig = ctx.fig;
            if (p.size() == 2) slot.seg = segment_index(ctx.fig, p[0], n.locs[0]);
        } else {
            if (p.size() > 3) fail(n.loc(), fmt::format("attribute name '{}' has too many parts", n.str()));
            if (p.size() >= 2) slot.fig = figure_index(p[0], n.locs[0]);
            if (p.size() == 3) slot.seg = segment_index(slot.fig, p[1], n.locs[1]);
        }
        std::vector<Attribute>& list = attribute_list(slot);
        const std::string& name = p.back();
        auto it = std::find_if(list.begin(), list.end(), [&](const Attribute& a) { return a.name == name; });
        if (it == list.end()) {
            list.push_back(Attribute{});
            list.back().name = name;
            list.back().loc = n.locs.back();
            it = list.end() - 1;
        }
        slot.index = static_cast<size_t>(it - list.begin());
        return slot;
    }

    std::vector<Attribute>& attribute_list(const AttrSlot& slot) {
        if (slot.seg >= 0) return seg(slot.fig, slot.seg).attributes;
        if (slot.fig >= 0) return fig(slot.fig).attributes;
        return scene_.attributes;
    }

    size_t camera_slot(const std::string& name, SourceLoc loc) {
        for (size_t i = 0; i < scene_.cameras.size(); ++i)
            if (scene_.cameras[i].name == name) return i;
        Camera c;
        c.name = name;
        c.loc = loc;
        scene_.cameras.push_back(std::move(c));
        return scene_.cameras.size() - 1;
    }

    size_t constraint_slot(const std::string& figure, const std::string& name, SourceLoc loc) {
        for (size_t i = 0; i < scene_.constraints.size(); ++i)
            if (scene_.constraints[i].figure == figure && scene_.constraints[i].name == name) return i;
        Constraint c;
        c.name = name;
        c.figure = figure;
        c.loc = loc;
        scene_.constraints.push_back(std::move(c));
        return scene_.constraints.size() - 1;
    }

    size_t motion_slot(const std::string& group, const std::string& name, SourceLoc loc) {
        for (size_t i = 0; i < scene_.motions.size(); ++i)
            if (scene_.motions[i].group == group && scene_.motions[i].name == name) {
                // Declared again (a block or a '->' statement): the fields it
                // gives are set again, the others keep their values (A.3.9),
                // and the field order applies within this declaration.
                scene_.motions[i].declaration_begin = scene_.motions[i].fields.size();
                return i;
            }
        Motion m;
        m.name = name;
        m.group = group;
        m.loc = loc;
        scene_.motions.push_back(std::move(m));
        return scene_.motions.size() - 1;
    }

    void record_group(MotionGroup g) {
        for (MotionGroup& existing : scene_.motion_groups)
            if (existing.name == g.name) {
                existing = std::move(g);
                return;
            }
        scene_.motion_groups.push_back(std::move(g));
    }

    void record_posture(int f, PostureRecord r) {
        auto& list = fig(f).postures;
        for (PostureRecord& existing : list)
            if (existing.name == r.name) {
                existing = std::move(r);
                return;
            }
        list.push_back(std::move(r));
    }

    // ---- fields ----

    // A field that is kept but changes nothing posed or rendered (a light's
    // intensity) warns, so that a user does not wonder why it does nothing.
    // Once per place it is written, not per read: a figure file instantiated
    // twice is one text, and one warning each.
    void warn_if_no_effect(const FieldSet& fields, const std::string& field, SourceLoc loc) {
        if (!fields.keeps(field) && fields.inert.empty()) return;
        const uint32_t file = sources_.inclusion(loc.inclusion).file;
        if (!no_effect_warned_.emplace(file, loc.offset).second) return;
        std::string message = fmt::format("'{}' is kept, has no effect on rendering", field);
        if (!fields.inert.empty()) message += fmt::format(" ({})", fields.inert);
        sink_.warning(loc, std::move(message));
    }

    static void set_extra(ExtraFields& extra, const std::string& field, Value v) {
        for (auto& [name, value] : extra)
            if (name == field) {
                value = std::move(v);
                return;
            }
        extra.emplace_back(field, std::move(v));
    }

    // Names in a field whose value names constructs (docs/conventions.md
    // "Names and fields"): a bare name is the construct, not a variable.
    static std::vector<NamedRef> names_in(const Expr& e) {
        std::vector<NamedRef> names;
        auto one = [&](const Expr& x) {
            if (x.kind == ExprKind::Name && x.name.parts.size() == 1)
                names.push_back({x.name.parts[0], x.loc});
            else if (x.kind == ExprKind::String)
                names.push_back({x.text, x.loc});
            else
                fail(x.loc, "expected an attribute name");
        };
        if (e.kind == ExprKind::Vector)
            for (const ExprPtr& item : e.items) one(*item);
        else if (e.kind == ExprKind::Paren)
            one(*e.items[0]);
        else
            one(e);
        return names;
    }

    SiteRef site_ref_in(const Expr& e, const Scope& scope) {
        const Expr* x = &e;
        while (x->kind == ExprKind::Paren) x = x->items[0].get();
        if (x->kind == ExprKind::Name) return SiteRef{x->name.parts, x->loc};
        if (x->kind == ExprKind::Cast && x->cast == CastKind::Site) return SiteRef{eval_.eval(*x, scope).ref.path, x->loc};
        if (x->kind == ExprKind::String) return SiteRef{split_dots(x->text), x->loc};
        fail(e.loc, "expected the name of a site, such as segment.site");
    }

    void set_field(Ctx& ctx, const std::string& field, SourceLoc field_loc, const Stmt& s) {
        const Expr& expr = *s.value;
        const SourceLoc start = expr_start(expr);
        auto value = [&]() { return eval_.eval(expr, *ctx.scope); };
        switch (ctx.where) {
            case Where::Figure: {
                Figure& f = fig(ctx.fig);
                if (field == "archive") {
                    f.archive = to_string_value(value(), "the archive file name");
                    // The archive format is not documented anywhere we have;
                    // say so rather than silently look elsewhere.
                    sink_.warning(start, fmt::format("archive files are not read; the psurfs of figure '{}' are looked "
                                                     "for in folders only",
                                                     f.name));
                } else if (field == "root") {
                    f.root = site_ref_in(expr, *ctx.scope);
                } else if (field == "location") {
                    f.location = to_transform(value());
                    f.location_loc = start;
                }
                return;
            }
            case Where::Segment: {
                Segment& sg = seg(ctx.fig, ctx.seg);
                if (field == "psurf") {
                    sg.psurf_file = to_string_value(value(), "the psurf file name");
                    sg.psurf_loc = start;
                    sg.psurf_dir = ctx.dir;
                } else if (field == "attribute" || field == "attributes") {
                    std::vector<NamedRef> names = names_in(expr);
                    for (const ExprPtr& more : s.values) {
                        std::vector<NamedRef> extra = names_in(*more);
                        names.insert(names.end(), extra.begin(), extra.end());
                    }
                    if (field == "attribute" && names.size() != 1)
                        fail(start, "'attribute' takes one name; use 'attributes' for a list");
                    sg.attribute_names = std::move(names);
                    sg.attributes_loc = start;
                } else if (field == "path") {
                    sg.path = parse_path(value(), start);
                } else if (field == "color") {
                    sg.light_color = to_triplet(value(), "the light colour");
                } else if (field == "ambient") {
                    sg.light_ambient = to_triplet(value(), "the light's ambient colour");
                } else {
                    set_extra(sg.extra, field, value());
                }
                return;
            }
            case Where::Site: {
                Site& site = seg(ctx.fig, ctx.seg).sites[ctx.site];
                site.location = to_transform(value());
                return;
            }
            case Where::Joint: {
                Joint& j = fig(ctx.fig).joints[ctx.joint];
                if (field == "type") {
                    Value given;
                    try {
                        given = value();
                    } catch (const UnboundValue&) {
                        // Unknown, so the displacement cannot be checked against it.
                        j.type_unbound = true;
                        return;
                    }
                    j.type_unbound = false;
                    std::vector<JointPrimitive> type = to_joint_type(given);
                    if (type.size() > 3)
                        fail(start, fmt::format("a joint type has at most three primitives; this one has {}", type.size()));
                    j.type = std::move(type);
                    j.has_type = true;
                    j.type_loc = start;
                } else if (field == "displacement") {
                    j.displacement = value();
                } else if (field == "ulimit") {
                    j.ulimit = value();
                } else if (field == "llimit") {
                    j.llimit = value();
                } else {
                    set_extra(j.extra, field, value());
                }
                return;
            }
            case Where::Attribute: {
                Attribute& a = attribute_list(ctx.attr)[ctx.attr.index];
                if (field == "glossiness") {
                    const double g = to_scalar(value());
                    // A negative exponent makes the highlight grow without
                    // bound away from the mirror direction.
                    if (g < 0) fail(start, fmt::format("glossiness is an exponent and cannot be negative, not {:g}", g));
                    a.glossiness = g;
                    return;
                }
                if (kAttributeFields.keeps(field)) {
                    set_extra(a.extra, field, value());
                    return;
                }
                Value v = value();
                if (field == "rgb") {
                    a.rgb = to_triplet(v, "rgb");
                    return;
                }
                // ambient, diffuse, specular: a triplet, or a scalar times rgb.
                std::optional<Imath::V3d>& triplet = field == "ambient" ? a.ambient : field == "diffuse" ? a.diffuse : a.specular;
                std::optional<double>& scalar =
                    field == "ambient" ? a.ambient_scalar : field == "diffuse" ? a.diffuse_scalar : a.specular_scalar;
                if (v.kind == ValueKind::Vector && v.items.size() == 3) {
                    triplet = to_triplet(v, field.c_str());
                    scalar.reset();
                } else {
                    scalar = to_scalar(v);
                    triplet.reset();
                }
                return;
            }
            case Where::Constraint: {
                Constraint& c = scene_.constraints[ctx.constraint];
                Value v = value();
                if (field == "type") c.type = v;
                else if (field == "end") c.end = v;
                else if (field == "goal") c.goal = v;
                else if (field == "startjoint") c.startjoint = v;
                else if (field == "weight") c.weight = v;
                else set_extra(c.extra, field, std::move(v));
                return;
            }
            case Where::Motion:
                // The field counts as given even when its value is bad, so a
                // bad value is one error, not also a "missing field".
                note_motion_field(scene_.motions[ctx.motion], field, field_loc);
                set_motion_value(scene_.motions[ctx.motion], field, value());
                return;
            case Where::Camera: {
                Camera& c = scene_.cameras[ctx.camera];
                if (field == "location") {
                    c.location = to_transform(value());
                } else if (field == "fov") {
                    double fov = to_angle(value());
                    // Below a thousandth of a degree or at 180 the projection degenerates.
                    if (!(fov >= 1e-5 && fov < kPi))
                        fail(start, fmt::format("a camera's fov must lie between 0deg and 180deg, not {}deg",
                                                fov / kDegree));
                    c.fov = fov;
                } else if (field == "vrpd") {
                    double vrpd = to_distance(value());
                    if (vrpd < 0) fail(start, "a camera's vrpd is a distance in front of it and cannot be negative");
                    c.vrpd = vrpd;
                } else if (field == "window") {
                    c.window = to_string_value(value(), "the window name");
                }
                return;
            }
            case Where::Top:
            case Where::MotionGroup: break;
        }
        fail(field_loc, fmt::format("'{}' is not a field here", field));
    }

    Path parse_path(const Value& v, SourceLoc loc) {
        std::vector<Value> items = to_list(v);
        if (items.size() < 3)
            fail(loc, "a path is (\"spline\", samples, (site)point, (site)pnt0, t0, ...)");
        Path p;
        p.loc = loc;
        p.method = to_string_value(items[0], "the path method");
        if (p.method != "spline")
            fail(items[0].loc, fmt::format("unknown path method \"{}\" (known: \"spline\")", p.method));
        // The number of samples may be left out: "default 31" (A.3.3).
        if (items[1].kind == ValueKind::Reference) {
            items.insert(items.begin() + 1, Value::make_number(31, Dim{}, items[1].loc));
        } else {
            double n = to_scalar(items[1]);
            if (n != std::floor(n) || n < 2 || n > 100000)
                fail(items[1].loc, fmt::format("the number of path samples must be a whole number from 2 to 100000, not {}",
                                               format_value(items[1])));
            p.samples = static_cast<int>(n);
        }
        path_samples_ += static_cast<uint64_t>(p.samples);
        if (path_samples_ > options_.limits.path_samples)
            fail(items[1].loc, fmt::format("the paths' samples add up to more than {} (the limit path-samples)",
                                           options_.limits.path_samples));
        auto site_of = [&](const Value& x) {
            if (x.kind != ValueKind::Reference || x.ref.kind != CastKind::Site)
                fail(x.loc, fmt::format("expected a site reference such as (site)pnt0, found {}", value_phrase(x)));
            return SiteRef{x.ref.path, x.loc};
        };
        p.point = site_of(items[2]);
        if ((items.size() - 3) % 2 != 0)
            fail(items.back().loc, "path sites come in pairs: (site)pnt, time");
        if (items.size() < 7) fail(loc, "a spline path needs at least two sites");
        double last_t = -INFINITY;
        for (size_t i = 3; i + 1 < items.size(); i += 2) {
            PathPoint pp{site_of(items[i]), to_scalar(items[i + 1])};
            if (pp.t <= last_t)
                fail(items[i + 1].loc, fmt::format("path times must increase; {} follows {}", pp.t, last_t));
            // The spline's tangents divide by the gaps: a gap of 1e-320
            // overflows them to inf, and the path's poses to NaN (found by
            // fuzzing). A nanosecond is finer than any frame.
            constexpr double kMinGap = 1e-9;
            if (pp.t - last_t < kMinGap)
                fail(items[i + 1].loc, fmt::format("path times {:g} and {:g} are closer than {:g}; they must differ by "
                                                   "at least that",
                                                   last_t, pp.t, kMinGap));
            last_t = pp.t;
            p.points.push_back(std::move(pp));
        }
        return p;
    }

    void note_motion_field(Motion& m, const std::string& field, SourceLoc loc) {
        auto order = [](std::string_view f) {
            return static_cast<size_t>(std::find(kMotionFieldOrder.begin(), kMotionFieldOrder.end(), f) -
                                       kMotionFieldOrder.begin());
        };
        const auto declaration = m.fields.begin() + static_cast<std::ptrdiff_t>(m.declaration_begin);
        for (auto it = declaration; it != m.fields.end(); ++it)
            if (it->first == field) fail(loc, fmt::format("motion field '{}' is given twice", field));
        // Out of order is an error, but the value is still kept so that the
        // motion is not also reported as missing the field.
        for (auto it = declaration; it != m.fields.end(); ++it)
            if (order(it->first) > order(field)) {
                sink_.error(loc, fmt::format("motion field '{}' must come before '{}' (A.3.11 order: {})", field,
                                             it->first, join(kMotionFieldOrder, ", ")));
                break;
            }
        m.fields.emplace_back(field, loc);
    }

    void set_motion_value(Motion& m, const std::string& field, const Value& v) {
        if (field == "figure") {
            if (v.kind == ValueKind::String) {
                Value r;
                r.kind = ValueKind::Reference;
                r.ref = Reference{CastKind::Figure, {v.text}};
                r.loc = v.loc;
                m.figure = r;
            } else if (v.kind == ValueKind::Reference && v.ref.kind == CastKind::Figure) {
                m.figure = v;
            } else {
                fail(v.loc, fmt::format("a motion's figure is a figure reference such as (figure)name, not {}",
                                        value_phrase(v)));
            }
        } else if (field == "type") {
            m.type = to_string_value(v, "the motion type");
            if (std::find(kMotionTypes.begin(), kMotionTypes.end(), m.type) == kMotionTypes.end())
                fail(v.loc, fmt::format("unknown motion type \"{}\" (known: \"{}\")", m.type, join(kMotionTypes, "\", \"")));
        } else if (field == "starttime") {
            m.starttime = to_time(v);
        } else if (field == "duration") {
            m.duration = to_time(v);
            if (m.duration < 0) fail(v.loc, "a motion's duration cannot be negative");
        } else if (field == "off") {
            double off = to_scalar(v);
            if (off != 0 && off != 1) fail(v.loc, "'off' is 0 or 1");
            m.off = off == 1;
        } else if (field == "velocitycontrol") {
            m.velocity_control = to_string_value(v, "the velocity control");
            if (std::find(kVelocityControls.begin(), kVelocityControls.end(), m.velocity_control) ==
                kVelocityControls.end())
                fail(v.loc, fmt::format("unknown velocity control \"{}\" (known: \"{}\")", m.velocity_control,
                                        join(kVelocityControls, "\", \"")));
        } else if (field == "data") {
            if (v.kind != ValueKind::Vector) {
                Value vec;
                vec.kind = ValueKind::Vector;
                vec.loc = v.loc;
                vec.items.push_back(v);
                m.data = vec;
            } else {
                m.data = v;
            }
        }
    }

    // ---- other statements ----

    void exec_connect(const Stmt& s, Ctx& ctx) {
        if (ctx.where != Where::Joint) fail(s.loc, "'connect' belongs inside a joint block");
        Joint& j = fig(ctx.fig).joints[ctx.joint];
        j.connected = true;
        j.from = SiteRef{s.connect_from.parts, s.connect_from.loc()};
        j.to = SiteRef{s.connect_to.parts, s.connect_to.loc()};
        j.connect_loc = s.loc;
    }

    void exec_include(const Stmt& s, Ctx& ctx) {
        std::optional<OpenedFile> opened = open_file(s.file, s.file_loc, ctx, InclusionKind::Include, "include file");
        if (!opened) return;
        // The effect is that of inserting the file's text here (A.3.12), with
        // names in it found from its own folder.
        Ctx inner = ctx;
        inner.dir = folder_of(opened->path);
        exec_all(opened->parsed.statements, inner);
        close_file();
    }

    // The single `kind (params) { body }` block of a figure, posture or
    // motion group file.
    const Stmt* file_block(const OpenedFile& f, BlockKind kind, SourceLoc named_at, Ctx& file_ctx) {
        const Stmt* header = nullptr;
        for (const StmtPtr& s : f.parsed.statements) {
            bool is_header = (s->kind == StmtKind::FileHeader && s->block == kind) ||
                             (kind == BlockKind::Figure && s->kind == StmtKind::Block && s->block == kind && s->has_body);
            if (is_header) {
                if (header)
                    fail(s->loc, fmt::format("a {0} file holds one {0} block; this is a second one", block_kind_name(kind)));
                header = s.get();
            } else if (s->kind == StmtKind::Assign) {
                exec(*s, file_ctx);  // variables before the block
            } else {
                fail(s->loc, fmt::format("a {0} file holds one '{0} (parameters) {{ ... }}' block; found another statement",
                                         block_kind_name(kind)));
            }
        }
        if (!header)
            fail(named_at, fmt::format("'{}' has no '{} (parameters) {{ ... }}' block", f.path, block_kind_name(kind)));
        return header;
    }

    void bind_parameters(const Stmt& header, const Stmt& use, const std::vector<Value>& args, const std::string& path,
                         Scope& scope) {
        if (header.params.size() != use.args.size()) {
            std::string names;
            for (const std::string& p : header.params) names += (names.empty() ? "" : ", ") + p;
            fail(use.args.empty() ? use.file_loc : use.args[0]->loc,
                 fmt::format("'{}' takes {} parameter{}{}, but {} {} given", path, header.params.size(),
                             header.params.size() == 1 ? "" : "s", names.empty() ? "" : " (" + names + ")",
                             use.args.size(), use.args.size() == 1 ? "was" : "were"));
        }
        for (size_t i = 0; i < header.params.size(); ++i) scope.variables[parameter_name(header, i)] = args[i];
    }

    static const std::string& parameter_name(const Stmt& header, size_t i) {
        if (is_keyword(header.params[i]))
            fail(header.param_locs[i], fmt::format("'{}' is a keyword and cannot name a parameter", header.params[i]));
        return header.params[i];
    }

    void exec_instantiate(const Stmt& s, Ctx& ctx) {
        const char* what = block_kind_name(s.block);
        check_name(s.name, what);
        std::vector<Value> args;
        for (const ExprPtr& a : s.args) {
            try {
                args.push_back(eval_.eval(*a, *ctx.scope));
            } catch (const UnboundValue& u) {
                args.push_back(unbound_value(u.loc));  // the file is read with that parameter unbound too
            }
        }
        switch (s.block) {
            case BlockKind::Figure: {
                if (ctx.where != Where::Top) fail(s.loc, fmt::format("a figure cannot be declared inside {}", where_name(ctx)));
                if (s.name.parts.size() != 1) fail(s.name.loc(), "a figure name is a single name");
                int f = figure_index(s.name.parts[0], s.name.loc());
                std::optional<OpenedFile> opened = open_file(s.file, s.file_loc, ctx, InclusionKind::FigureFile, "figure file");
                if (opened) {
                    fig(f).figure_file = opened->path;
                    run_file_block(*opened, s, args, BlockKind::Figure, ctx, [&](Ctx& c) {
                        c.where = Where::Figure;
                        c.fig = f;
                    });
                    close_file();
                }
                if (s.has_body) {
                    Ctx inner = ctx;
                    inner.where = Where::Figure;
                    inner.fig = f;
                    exec_all(s.body, inner);
                }
                return;
            }
            case BlockKind::Posture:
            case BlockKind::PostureRef: {
                if (s.has_body) fail(s.loc, fmt::format("a {} read from a file takes no block", what));
                int f = -1;
                if (ctx.where == Where::Figure && s.name.parts.size() == 1)
                    f = ctx.fig;
                else if (ctx.where == Where::Top && s.name.parts.size() == 2)
                    f = figure_index(s.name.parts[0], s.name.loc());
                else
                    fail(s.loc, fmt::format("a {} belongs inside a figure block (or is named FIGURE.NAME at top level)", what));
                bool instantiate = s.block == BlockKind::Posture;
                record_posture(f, PostureRecord{s.name.parts.back(), s.file, args, instantiate, s.loc});
                // A postureref is only recorded: its file may name things that
                // do not exist yet (A.3.10).
                if (!instantiate) return;
                std::optional<OpenedFile> opened = open_file(s.file, s.file_loc, ctx, InclusionKind::PostureFile, "posture file");
                if (!opened) return;
                run_file_block(*opened, s, args, BlockKind::Posture, ctx, [&](Ctx& c) {
                    c.where = Where::Figure;
                    c.fig = f;
                    c.posture = true;
                });
                close_file();
                return;
            }
            case BlockKind::MotionGroup: {
                if (ctx.where != Where::Top) fail(s.loc, "a motion group must be declared at top level");
                if (s.has_body) fail(s.loc, "a motion group read from a file takes no block");
                if (s.name.parts.size() != 1) fail(s.name.loc(), "a motion group name is a single name");
                record_group(MotionGroup{s.name.parts[0], s.file, args, s.loc});
                std::optional<OpenedFile> opened =
                    open_file(s.file, s.file_loc, ctx, InclusionKind::MotionGroupFile, "motion group file");
                if (!opened) return;
                run_file_block(*opened, s, args, BlockKind::MotionGroup, ctx, [&](Ctx& c) {
                    c.where = Where::MotionGroup;
                    c.group = s.name.parts[0];
                });
                close_file();
                return;
            }
            default: fail(s.loc, fmt::format("a {} cannot be read from a file", what));
        }
    }

    template <typename Setup>
    void run_file_block(const OpenedFile& opened, const Stmt& use, const std::vector<Value>& args, BlockKind kind,
                        const Ctx& ctx, Setup setup) {
        // The file's parameters and variables live in a scope of their own.
        Scope scope;
        scope.parent = ctx.scope;
        Ctx file_ctx;
        file_ctx.dir = folder_of(opened.path);
        file_ctx.scope = &scope;
        try {
            const Stmt* header = file_block(opened, kind, use.file_loc, file_ctx);
            bind_parameters(*header, use, args, opened.path, scope);
            setup(file_ctx);
            exec_all(header->body, file_ctx);
        } catch (const EvalError& e) {
            sink_.error(e.loc, e.message);
        }
    }

    Scene& scene_;
    const LoadOptions& options_;
    uint64_t files_read_ = 1;  // the environment itself
    uint64_t path_samples_ = 0;
    DiskFiles disk_;
    const FileProvider& files_;
    SourceManager& sources_;
    DiagnosticSink& sink_;
    Evaluator eval_;
    Scope globals_;
    std::vector<std::string> stack_;          // identities of the files being read
    std::vector<std::string> display_stack_;  // their paths, for messages
    std::set<std::pair<uint32_t, uint32_t>> no_effect_warned_;  // (file, offset) of fields warned about
};

}  // namespace

Scene load_scene_text(const std::string& path, std::string text, const LoadOptions& options, SourceManager& sources,
                      DiagnosticSink& sink) {
    Scene scene;
    scene.path = path;
    Loader(scene, options, sources, sink).run_root(path, std::move(text));
    resolve_scene(scene, options, sources, sink);
    return scene;
}

Scene load_scene(const std::string& path, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink) {
    Scene scene;
    scene.path = path;
    Loader(scene, options, sources, sink).run_root(path, std::nullopt);
    resolve_scene(scene, options, sources, sink);
    return scene;
}

}  // namespace peabody
