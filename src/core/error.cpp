#include "core/error.h"

#include <new>

namespace peabody {

Error::Error(const std::string& message, ErrorKind kind) : std::runtime_error(message), kind_(kind) {}

Error Error::in_option(const std::string& option, const std::string& text, size_t offset, const std::string& message,
                       ErrorKind kind) {
    // The option's value becomes a one-file source, named after the option,
    // so that it prints with the core's diagnostics like any file.
    auto sources = std::make_shared<SourceManager>();
    const uint32_t file = sources->add_file(option, text);
    const uint32_t inclusion = sources->add_inclusion(file, InclusionKind::Root, SourceLoc{});
    Error e(message, kind);
    e.sources_ = std::move(sources);
    e.loc_ = SourceLoc{inclusion, static_cast<uint32_t>(offset)};
    return e;
}

Error Error::within(const std::string& context) const {
    Error e(context + what(), kind_);
    e.sources_ = sources_;
    e.loc_ = loc_;
    return e;
}

Error as_error(const std::exception& e) {
    if (const auto* error = dynamic_cast<const Error*>(&e)) return *error;
    if (dynamic_cast<const std::bad_alloc*>(&e)) return Error("out of memory (a smaller --res or scene would fit)");
    return Error(e.what());
}

}  // namespace peabody
