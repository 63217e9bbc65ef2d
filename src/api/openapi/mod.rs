//! The OpenAPI document: its base (title, conventions, the bearer scheme), the paths the handlers
//! declare, its exact rules ([`rules`]) and its examples ([`examples`]).

pub mod examples;
pub mod rules;

use utoipa::OpenApi;

use crate::api::http;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "airdrop-planner",
        description = "Mission planning for cargo drops from low-speed aircraft and UAVs: impact point, time to \
target, release point and trajectory.\n\nConventions: SI units, the unit in each field name; a local east-north-up \
frame in metres on a flat earth, `up_m = 0` on the ground plane; angles in degrees true, clockwise from north. Wind \
is the air's velocity over the ground: as a vector it says where the air goes, as `from_deg` where it comes from (a \
wind from 270 blows toward the east). Unknown fields are refused, and so is `null` (leave a field out to take its \
default). Every error, unknown routes (404) included, is RFC 9457 `application/problem+json`.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0")
    ),
    servers((url = "/", description = "The instance serving this document")),
    // Access keys are a setting: every operation may be called without (the empty requirement)
    // or with a bearer key, so the document does not depend on the configuration.
    security((), ("bearer" = [])),
    modifiers(&BearerScheme),
    tags(
        (name = "ballistics", description = "Drop planning"),
        (name = "weather", description = "Weather data in the forms crews have it"),
        (name = "terrain", description = "The elevation models the server loaded"),
        (name = "service", description = "Operations")
    )
)]
struct ApiDoc;

/// Declares the bearer scheme of the access keys (`--api-keys-file`).
struct BearerScheme;

impl utoipa::Modify for BearerScheme {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let components = openapi.components.get_or_insert_with(Default::default);
        let scheme = HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "An access key of the server's key file, when it has one: `Authorization: Bearer <key>` (a \
                 missing or wrong key is 401).",
            ))
            .build();
        components.add_security_scheme("bearer", SecurityScheme::Http(scheme));
    }
}

/// The document before the handlers' paths.
pub fn base() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// The whole document of a server whose trajectories have at most `max_trajectory_points`.
pub fn document(max_trajectory_points: usize) -> serde_json::Value {
    rules::exact(http::routes(base()).split_for_parts().1, max_trajectory_points)
}
