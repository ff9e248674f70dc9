// The one exception type of the core: carries a public status code and a message.
// Thrown anywhere below the API layer; api/ catches it and turns it into lg_status + text.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace lg {

enum class Status : int32_t {
    Ok = 0,
    InvalidArgument = 1,
    OutOfMemory = 2,
    Io = 3,
    Format = 4,
    NotFound = 5,
    Unsupported = 6,
    Cancelled = 7,
    Internal = 8,
};

class Error : public std::runtime_error {
public:
    Error(Status status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    Status status() const { return status_; }

private:
    Status status_;
};

[[noreturn]] inline void fail(Status status, const std::string& message) {
    throw Error(status, message);
}

}  // namespace lg
