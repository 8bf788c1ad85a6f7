// Errors that stop what was being done: the one error path of the renderer,
// the image readers and writers and the commands (docs/rendering.md
// "Errors").
//
// The language core reports problems in the input into a DiagnosticSink and
// keeps going, so that one run lists every problem (diagnostics.h). Code
// that cannot go on past its first problem (rendering a frame, writing an
// image, a command's own checks) throws an Error instead: one type, carrying
// the message, whether the input is to blame, and, when the problem is in a
// text (an option's value), that text and the position in it. It is never
// an empty string, an out-parameter or a field of a result.
//
// Each command catches it in one place and prints it as a diagnostic
// (cli_common.h, report_error): "--frames:1:5: error: MESSAGE", the text and
// a caret, when it has a position; else "peabody COMMAND: error: MESSAGE".
// Where a command goes on after an error (the other frames of a sequence,
// the other outputs of a frame, the other lights of a relighting), it
// catches there and reports the same way.
#pragma once

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/source.h"

namespace peabody {

enum class ErrorKind {
    Input,    // the input or the command line is wrong: exit status 2, nothing written
    Failure,  // anything else (a file that cannot be written, a library's error): exit status 1
};

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message, ErrorKind kind = ErrorKind::Failure);

    // A mistake at byte `offset` of `text`, the value of `option`
    // ("--frames"), shown like one in a file: "--frames:1:5: error: ...".
    static Error in_option(const std::string& option, const std::string& text, size_t offset,
                           const std::string& message, ErrorKind kind = ErrorKind::Input);

    ErrorKind kind() const { return kind_; }
    // The text the error points into and where; null and invalid when it
    // points nowhere.
    const SourceManager* sources() const { return sources_.get(); }
    SourceLoc loc() const { return loc_; }

    // The same error, its message led by `context` ("frame 3: ").
    Error within(const std::string& context) const;

private:
    ErrorKind kind_;
    std::shared_ptr<const SourceManager> sources_;  // shared: an exception is copied
    SourceLoc loc_;
};

inline Error input_error(const std::string& message) { return Error(message, ErrorKind::Input); }

// Any exception as an Error, for where a command reports it: an Error as it
// is, std::bad_alloc as running out of memory, any other with its what().
Error as_error(const std::exception& e);

}  // namespace peabody
