#pragma once
// AdvisoryService.TorqueDrag: the request's well file through the engine's whole-well torque &
// drag (annulus/well), with the served model's slim-hole section where its geometry matches.
#include <grpcpp/support/status.h>

#include <cstddef>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/v1/advisory.pb.h"
#include "annulus/well/well.hpp"
#include "server/model_store.hpp"

namespace annulus::server {

// The largest well file a TorqueDrag takes (TorqueDragRequest.well_yaml): below the server's
// default 1 MiB message limit (max_message_bytes), so that the refusal names the field.
inline constexpr std::size_t kMaxWellYaml_bytes = 512u << 10;

// Validates `req` (every problem named: well_yaml, its entries as well_yaml.<key path>, operation,
// bit_depth_m) and answers it; `model` may be null (soft-string throughout).
// The engine names a well file's entries from its root ("well.survey_md_inc_azi[3].md_m"); a
// request holds them in `field` (well_yaml, config.well_yaml): the problems renamed under it.
InputError inWellYaml(const InputError& e, const std::string& field);

// A well file sent in a request field: at most kMaxWellYaml_bytes, validated by the engine's
// loader; InputError naming `field` or `field.<key path>`.
well::Well wellFromYaml(const std::string& text, const std::string& field);

grpc::Status torqueDrag(const v1::TorqueDragRequest& req, const LoadedModel* model,
                        v1::TorqueDragResponse* resp);

}  // namespace annulus::server
