//! The one port: `/` the page, `/app.js` its script, `/ws` the WebSocket
//! (token, Origin and client count checked before the upgrade) and
//! `/api/state` the JSON snapshot.

use std::collections::HashMap;
use std::sync::Arc;

use axum::extract::{Query, State, WebSocketUpgrade};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;

use super::client;
use super::hub::Hub;

/// The page: HTML around one canvas.
const PAGE: &str = include_str!("page.html");
/// The page's script: frames onto the canvas, input back.
const SCRIPT: &str = include_str!("app.js");

/// Largest WebSocket message read at all (bytes); between
/// [`super::protocol::MAX_MESSAGE_BYTES`] and this, a message is refused
/// with an error message, beyond it the connection is closed.
const HARD_MESSAGE_LIMIT: usize = 256 * 1024;

/// Who may connect.
#[derive(Debug, Clone)]
pub struct Access {
    /// Clients at most at once.
    pub max_clients: usize,
    /// Required as `?token=` when set (non-loopback hosts).
    pub token: Option<String>,
}

#[derive(Clone)]
struct Ctx {
    hub: Arc<Hub>,
    access: Arc<Access>,
}

/// The routes of a session.
pub fn router(hub: Arc<Hub>, access: Access) -> axum::Router {
    axum::Router::new()
        .route("/", get(page))
        .route("/app.js", get(script))
        .route("/ws", get(websocket))
        .route("/api/state", get(state))
        .with_state(Ctx {
            hub,
            access: Arc::new(access),
        })
}

async fn page() -> Response {
    no_store(Html(PAGE).into_response())
}

async fn script() -> Response {
    no_store(
        (
            [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
            SCRIPT,
        )
            .into_response(),
    )
}

fn no_store(mut r: Response) -> Response {
    r.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

/// Whether `given` is the token (compared in time independent of where they differ).
fn token_ok(access: &Access, given: Option<&String>) -> bool {
    let Some(token) = &access.token else {
        return true;
    };
    let Some(given) = given else { return false };
    given.len() == token.len()
        && given
            .bytes()
            .zip(token.bytes())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
}

/// Whether the request's `Origin` (when it sends one, as every browser
/// does) is this server's own, `http://` or `https://` plus its `Host`.
pub fn origin_ok(headers: &HeaderMap) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else {
        return true;
    };
    let (Ok(origin), Some(Ok(host))) = (
        origin.to_str(),
        headers.get(header::HOST).map(|h| h.to_str()),
    ) else {
        return false;
    };
    origin
        .strip_prefix("http://")
        .or_else(|| origin.strip_prefix("https://"))
        .is_some_and(|o| o.eq_ignore_ascii_case(host))
}

async fn websocket(
    State(ctx): State<Ctx>,
    Query(query): Query<HashMap<String, String>>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Response {
    if !token_ok(&ctx.access, query.get("token")) {
        return (StatusCode::FORBIDDEN, "wrong or missing token\n").into_response();
    }
    if !origin_ok(&headers) {
        return (StatusCode::FORBIDDEN, "the Origin is not this server's\n").into_response();
    }
    let Some(slot) = ctx.hub.join(ctx.access.max_clients) else {
        return (
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "{} clients connected already (--max-clients)\n",
                ctx.access.max_clients
            ),
        )
            .into_response();
    };
    let hub = ctx.hub.clone();
    upgrade
        .max_message_size(HARD_MESSAGE_LIMIT)
        .max_frame_size(HARD_MESSAGE_LIMIT)
        .on_upgrade(move |socket| client::run(socket, hub, slot))
}

async fn state(State(ctx): State<Ctx>, Query(query): Query<HashMap<String, String>>) -> Response {
    if !token_ok(&ctx.access, query.get("token")) {
        return (StatusCode::FORBIDDEN, "wrong or missing token\n").into_response();
    }
    no_store(axum::Json(ctx.hub.state_json()).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(origin: Option<&str>, host: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::HOST, HeaderValue::from_str(host).expect("ascii"));
        if let Some(o) = origin {
            h.insert(header::ORIGIN, HeaderValue::from_str(o).expect("ascii"));
        }
        h
    }

    #[test]
    fn only_the_servers_own_origin_passes() {
        assert!(origin_ok(&headers(
            Some("http://127.0.0.1:8080"),
            "127.0.0.1:8080"
        )));
        assert!(origin_ok(&headers(None, "127.0.0.1:8080")));
        assert!(!origin_ok(&headers(
            Some("http://evil.example"),
            "127.0.0.1:8080"
        )));
        assert!(!origin_ok(&headers(
            Some("http://127.0.0.1:8081"),
            "127.0.0.1:8080"
        )));
        assert!(!origin_ok(&headers(Some("null"), "127.0.0.1:8080")));
    }

    #[test]
    fn the_token_must_match_exactly() {
        let a = Access {
            max_clients: 1,
            token: Some("abcd".into()),
        };
        assert!(token_ok(&a, Some(&"abcd".to_string())));
        assert!(!token_ok(&a, Some(&"abce".to_string())));
        assert!(!token_ok(&a, Some(&"abc".to_string())));
        assert!(!token_ok(&a, None));
    }
}
