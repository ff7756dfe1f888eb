#pragma once
// Errors as SiLA 2 Part B says: gRPC status ABORTED whose message is a serialized SiLAError
// (SiLAFramework.proto), Base64-encoded as the status message must be text.
#include <grpcpp/support/status.h>
#include <string>

namespace labseq::sila {

// A defined execution error: `feature` is fully qualified ("org.labseq/robot/FunctionRunner/v1"),
// `id` the error's identifier in it.
grpc::Status definedError(const std::string& feature, const std::string& id, const std::string& message);
// A validation error of the fully qualified parameter ("org.labseq/robot/FunctionRunner/v1/Command/RunFunction/Parameter/Arguments").
grpc::Status validationError(const std::string& parameter, const std::string& message);
grpc::Status undefinedError(const std::string& message);
enum class Framework { ExecutionNotAccepted = 0, InvalidExecutionUuid = 1, ExecutionNotFinished = 2, InvalidMetadata = 3, NoMetadataAllowed = 4 };
grpc::Status frameworkError(Framework type, const std::string& message);

// The status message's SiLAError back (tests and clients): false if it is not one.
bool decodeSilaError(const grpc::Status& status, std::string& serialized);

std::string base64(const std::string& bytes);
bool unbase64(const std::string& text, std::string& bytes);

}  // namespace labseq::sila
