#include "core/psurf_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <variant>

#include "core/file_io.h"
#include "core/psurf_bps.h"
#include "core/psurf_checks.h"
#include "core/psurf_text.h"

namespace peabody {

namespace fs = std::filesystem;

namespace {

bool has_extension(const std::string& path, std::string_view ext) {
    std::string e = fs::path(path).extension().string();
    if (e.size() != ext.size()) return false;
    for (size_t i = 0; i < e.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(e[i])) != ext[i]) return false;
    return true;
}

class Loader {
public:
    Loader(SourceManager& sources, DiagnosticSink& sink, SourceLoc named_at, const InputLimits& limits)
        : sources_(sources), sink_(sink), named_at_(named_at), limits_(limits) {}

    void read_error(const std::string& path, const std::string& why) {
        std::string message = fmt::format("cannot read '{}': {}", path, why);
        if (named_at_.valid())
            sink_.error(named_at_, std::move(message));
        else
            sink_.file_error(path, std::move(message));
    }

    void warning(const std::string& path, std::string message) {
        if (named_at_.valid())
            sink_.warning(named_at_, std::move(message));
        else
            sink_.add(DiagnosticSink::make(Severity::Warning, {}, path, std::move(message)));
    }

    // A bps has no lines to point at: its problems name the file and byte,
    // and say where it was named.
    void forward(const DiagnosticSink& from, DiagnosticSink& into) const {
        for (Diagnostic d : from.diagnostics()) {
            if (!d.loc.valid()) d.named_at = named_at_;
            into.add(std::move(d));
        }
    }

    std::shared_ptr<const Psurf> bps(const std::string& path, DiagnosticSink& into) {
        source_ = PsurfSource{path, SourceLoc::kNone, {}};
        DiagnosticSink decoding;
        std::shared_ptr<const Psurf> p = decode_bps_path(path, decoding);
        forward(decoding, into);
        return p;
    }

    std::shared_ptr<const Psurf> decode_bps_path(const std::string& path, DiagnosticSink& into) {
        std::optional<Psurf> p;
        // O_NONBLOCK: opening a named pipe must not wait for a writer.
        int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
        struct stat st {};
        if (fd >= 0 && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
            // A regular file: the arrays are read straight into the psurf.
            p = decode_bps_file(fd, static_cast<uint64_t>(st.st_size), path, into, limits_);
            ::close(fd);
        } else {
            if (fd >= 0) ::close(fd);
            // Missing, a directory, a pipe: the general reader gives the
            // right message, or the whole contents.
            auto r = read_file(path, limits_.file_bytes);
            if (auto* e = std::get_if<FileReadError>(&r)) {
                read_error(path, e->message);
                return nullptr;
            }
            p = decode_bps(std::get<std::string>(r), path, into, limits_);
        }
        if (!p) return nullptr;
        return std::make_shared<const Psurf>(std::move(*p));
    }

    // Text, or a bps under another extension (found by its magic).
    std::shared_ptr<const Psurf> text(const std::string& path) {
        source_ = PsurfSource{path, SourceLoc::kNone, {}};
        auto r = read_file(path, limits_.file_bytes);
        if (auto* e = std::get_if<FileReadError>(&r)) {
            read_error(path, e->message);
            return nullptr;
        }
        std::string& bytes = std::get<std::string>(r);
        if (has_bps_magic(bytes)) {
            DiagnosticSink decoding;
            std::optional<Psurf> p = decode_bps(bytes, path, decoding, limits_);
            forward(decoding, sink_);
            return p ? std::make_shared<const Psurf>(std::move(*p)) : nullptr;
        }
        uint32_t file = sources_.add_file(path, std::move(bytes));
        uint32_t inclusion = sources_.add_inclusion(file, InclusionKind::Psurf, named_at_);
        source_.inclusion = inclusion;
        std::optional<Psurf> p =
            parse_psurf_text(sources_.file(file).text, inclusion, sink_, limits_, &source_.face_offsets);
        return p ? std::make_shared<const Psurf>(std::move(*p)) : nullptr;
    }

    std::shared_ptr<const Psurf> pss(const std::string& path) {
        std::string bps_path = default_bps_path(path);
        std::error_code ec;
        fs::file_status pss_status = fs::status(path, ec);
        fs::file_status bps_status = fs::status(bps_path, ec);
        if (!fs::is_regular_file(bps_status)) return text(path);
        if (!fs::exists(pss_status)) return bps(bps_path, sink_);  // shipped without its source
        if (!fs::is_regular_file(pss_status)) return text(path);   // reports "is a directory" etc.

        std::error_code pss_ec, bps_ec;
        fs::file_time_type pss_time = fs::last_write_time(path, pss_ec);
        fs::file_time_type bps_time = fs::last_write_time(bps_path, bps_ec);
        if (pss_ec || bps_ec || bps_time < pss_time) return text(path);  // stale: the text is the truth

        // A broken cache must not break a scene whose source is at hand.
        DiagnosticSink scratch;
        if (auto p = bps(bps_path, scratch)) return p;
        std::string why = scratch.diagnostics().empty() ? std::string("it cannot be decoded")
                                                        : scratch.diagnostics().front().message;
        warning(path, fmt::format("ignoring '{}' ({}); reading '{}' instead", bps_path, why, path));
        return text(path);
    }

    // The last file read wins: a broken .bps given up for its text is not
    // what the psurf came from.
    PsurfSource source_;

private:
    SourceManager& sources_;
    DiagnosticSink& sink_;
    SourceLoc named_at_;
    const InputLimits& limits_;
};

}  // namespace

Diagnostic PsurfSource::face_warning(uint32_t face, std::string message, SourceLoc named_at) const {
    if (inclusion != SourceLoc::kNone && face < face_offsets.size())
        return DiagnosticSink::make(Severity::Warning, SourceLoc{inclusion, face_offsets[face]}, {}, std::move(message));
    // The message names the face by number; the file is the one read.
    Diagnostic d = DiagnosticSink::make(Severity::Warning, {}, path, std::move(message));
    d.named_at = named_at;
    return d;
}

void PsurfSource::check(const Psurf& psurf, SourceLoc named_at, DiagnosticSink& sink) const {
    check_psurf_orientation(
        psurf, [&](uint32_t face, std::string message) { return face_warning(face, std::move(message), named_at); }, sink);
}

std::string default_bps_path(const std::string& pss_path) {
    return fs::path(pss_path).replace_extension(".bps").string();
}

std::shared_ptr<const Psurf> load_psurf_file(const std::string& path, SourceManager& sources, DiagnosticSink& sink,
                                             SourceLoc named_at, const InputLimits& limits, PsurfSource* source) {
    Loader loader(sources, sink, named_at, limits);
    std::shared_ptr<const Psurf> p = has_extension(path, ".bps")   ? loader.bps(path, sink)
                                     : has_extension(path, ".pss") ? loader.pss(path)
                                                                   : loader.text(path);
    if (source) *source = std::move(loader.source_);
    return p;
}

std::shared_ptr<const Psurf> load_checked_psurf_file(const std::string& path, SourceManager& sources,
                                                     DiagnosticSink& sink, SourceLoc named_at, const InputLimits& limits,
                                                     PsurfSource* source) {
    PsurfSource read;
    std::shared_ptr<const Psurf> psurf = load_psurf_file(path, sources, sink, named_at, limits, &read);
    if (psurf) read.check(*psurf, named_at, sink);
    if (source) *source = std::move(read);
    return psurf;
}

bool is_psurf_file_name(const std::string& path) { return has_extension(path, ".pss") || has_extension(path, ".bps"); }

bool write_bps_file(const std::string& pss_path, const std::string& bps_path, SourceManager& sources,
                    DiagnosticSink& sink, const InputLimits& limits, BpsWritten* written) {
    std::error_code ec;
    if (pss_path == bps_path || fs::equivalent(pss_path, bps_path, ec)) {
        sink.file_error(bps_path, fmt::format("refusing to overwrite the text psurf '{}' with its bps", pss_path));
        return false;
    }
    auto r = read_file(pss_path, limits.file_bytes);
    if (auto* e = std::get_if<FileReadError>(&r)) {
        sink.file_error(pss_path, fmt::format("cannot read '{}': {}", pss_path, e->message));
        return false;
    }
    std::string& text = std::get<std::string>(r);
    if (has_bps_magic(text)) {
        sink.file_error(pss_path, fmt::format("'{}' is already a bps file, not a text psurf", pss_path));
        return false;
    }
    uint32_t file = sources.add_file(pss_path, std::move(text));
    uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, SourceLoc{});
    PsurfSource source;
    source.path = pss_path;
    source.inclusion = inclusion;
    std::optional<Psurf> p = parse_psurf_text(sources.file(file).text, inclusion, sink, limits, &source.face_offsets);
    if (!p) return false;
    source.check(*p, {}, sink);
    std::string message = write_file_atomic(bps_path, encode_bps(*p));
    if (!message.empty()) {
        sink.file_error(bps_path, fmt::format("cannot write '{}': {}", bps_path, message));
        if (written) written->write_failed = true;
        return false;
    }
    if (written) *written = BpsWritten{p->nodes.size(), p->face_count()};
    return true;
}

}  // namespace peabody
