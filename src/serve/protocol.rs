//! The WebSocket protocol of `serve` (docs/SERVE.md): the JSON messages a
//! browser sends, checked before anything acts on them, and the header of
//! each binary frame the server sends.

use serde::Deserialize;

/// Longest message a client may send (bytes); longer ones are refused.
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024;

/// Bytes of the header in front of every frame's image.
pub const FRAME_HEADER_BYTES: usize = 32;

/// The first four bytes of every frame message.
pub const FRAME_MAGIC: &[u8; 4] = b"CDF1";

/// How a frame's image is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageKind {
    /// Lossy, while anything moves.
    Jpeg = 0,
    /// Lossless, once the picture is still.
    Png = 1,
}

/// The header of a frame message: magic, image kind, frame number, the last
/// input number of the receiving client that the frame reflects (0: none)
/// and the simulated time, all little-endian.
pub fn frame_header(kind: ImageKind, frame: u64, input: u64, t_s: f64) -> [u8; FRAME_HEADER_BYTES] {
    let mut h = [0u8; FRAME_HEADER_BYTES];
    h[..4].copy_from_slice(FRAME_MAGIC);
    h[4] = kind as u8;
    h[8..16].copy_from_slice(&frame.to_le_bytes());
    h[16..24].copy_from_slice(&input.to_le_bytes());
    h[24..32].copy_from_slice(&t_s.to_le_bytes());
    h
}

/// Which pointer transition a pointer message reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointerKind {
    /// A button went down.
    Down,
    /// The pointer moved.
    Move,
    /// A button went up.
    Up,
}

/// Modifier keys held with an input.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mods {
    /// Shift.
    pub shift: bool,
    /// Control.
    pub ctrl: bool,
    /// Alt.
    pub alt: bool,
    /// Meta (Command, Windows).
    pub meta: bool,
}

/// One input message: its number (increasing per client) and what it says.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The client's number for this input, echoed in later frame headers.
    pub n: u64,
    /// What happened.
    pub what: InputKind,
    /// Modifiers held.
    pub mods: Mods,
}

/// What an input message reports; positions in frame pixels.
#[derive(Debug, Clone, PartialEq)]
pub enum InputKind {
    /// Pointer down, move or up, with the button (0 primary, 1 middle, 2 secondary).
    Pointer {
        /// Transition.
        kind: PointerKind,
        /// Position (px).
        x: f32,
        /// Position (px).
        y: f32,
        /// Button number.
        button: u8,
    },
    /// Wheel scroll at a position (px of scrolling).
    Wheel {
        /// Position (px).
        x: f32,
        /// Position (px).
        y: f32,
        /// Scroll (px).
        dx: f32,
        /// Scroll (px).
        dy: f32,
    },
    /// A key went down or up (the browser's `KeyboardEvent.key`).
    Key {
        /// The key's name.
        key: String,
        /// Pressed or released.
        down: bool,
    },
}

/// A message from a client.
#[derive(Debug, Clone, PartialEq)]
pub enum ClientMsg {
    /// The client has shown every frame up to this number.
    Ack(u64),
    /// An input.
    Input(Input),
}

/// Why a message was refused (the text goes back to the client).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refused {
    /// Over [`MAX_MESSAGE_BYTES`].
    TooLong(usize),
    /// Not JSON, or not the fields the type needs.
    Malformed(String),
    /// A `type` the server does not know.
    UnknownType(String),
    /// Binary messages are only sent, never received.
    Binary,
    /// Over the rate limit (messages per second).
    Flood(u32),
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooLong(n) => write!(
                f,
                "message of {n} bytes refused: at most {MAX_MESSAGE_BYTES} bytes"
            ),
            Self::Malformed(why) => write!(f, "malformed message: {why}"),
            Self::UnknownType(t) => write!(f, "unknown message type {t:?}"),
            Self::Binary => write!(f, "binary messages are not accepted"),
            Self::Flood(rate) => write!(f, "too many messages: at most {rate} per second"),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AckWire {
    #[serde(rename = "type")]
    _type: String,
    frame: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointerWire {
    #[serde(rename = "type")]
    _type: String,
    n: u64,
    kind: PointerKind,
    x: f32,
    y: f32,
    #[serde(default)]
    button: u8,
    #[serde(default)]
    mods: Mods,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelWire {
    #[serde(rename = "type")]
    _type: String,
    n: u64,
    x: f32,
    y: f32,
    dx: f32,
    dy: f32,
    #[serde(default)]
    mods: Mods,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyWire {
    #[serde(rename = "type")]
    _type: String,
    n: u64,
    key: String,
    down: bool,
    #[serde(default)]
    mods: Mods,
}

/// Longest key name accepted (`"ArrowRight"`, `"PageDown"`, one character).
const MAX_KEY_CHARS: usize = 16;

/// Parses one text message, refusing what is too long, not JSON, of an
/// unknown type or with coordinates that are not finite.
pub fn parse(text: &str) -> Result<ClientMsg, Refused> {
    if text.len() > MAX_MESSAGE_BYTES {
        return Err(Refused::TooLong(text.len()));
    }
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| Refused::Malformed(e.to_string()))?;
    let kind = value
        .get("type")
        .and_then(|t| t.as_str())
        .ok_or_else(|| Refused::Malformed("no \"type\" string".into()))?
        .to_string();
    let malformed = |e: serde_json::Error| Refused::Malformed(format!("{kind}: {e}"));
    let msg = match kind.as_str() {
        "ack" => {
            let a: AckWire = serde_json::from_value(value).map_err(malformed)?;
            ClientMsg::Ack(a.frame)
        }
        "pointer" => {
            let p: PointerWire = serde_json::from_value(value).map_err(malformed)?;
            finite(&[p.x, p.y])?;
            if p.button > 2 {
                return Err(Refused::Malformed(format!(
                    "pointer: button {} (use 0, 1 or 2)",
                    p.button
                )));
            }
            ClientMsg::Input(Input {
                n: p.n,
                what: InputKind::Pointer {
                    kind: p.kind,
                    x: p.x,
                    y: p.y,
                    button: p.button,
                },
                mods: p.mods,
            })
        }
        "wheel" => {
            let w: WheelWire = serde_json::from_value(value).map_err(malformed)?;
            finite(&[w.x, w.y, w.dx, w.dy])?;
            ClientMsg::Input(Input {
                n: w.n,
                what: InputKind::Wheel {
                    x: w.x,
                    y: w.y,
                    dx: w.dx,
                    dy: w.dy,
                },
                mods: w.mods,
            })
        }
        "key" => {
            let k: KeyWire = serde_json::from_value(value).map_err(malformed)?;
            if k.key.is_empty() || k.key.chars().count() > MAX_KEY_CHARS {
                return Err(Refused::Malformed(format!(
                    "key: a name of 1 to {MAX_KEY_CHARS} characters"
                )));
            }
            ClientMsg::Input(Input {
                n: k.n,
                what: InputKind::Key {
                    key: k.key,
                    down: k.down,
                },
                mods: k.mods,
            })
        }
        _ => return Err(Refused::UnknownType(kind.chars().take(40).collect())),
    };
    Ok(msg)
}

fn finite(values: &[f32]) -> Result<(), Refused> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Refused::Malformed(
            "coordinates must be finite numbers".into(),
        ))
    }
}

/// A token bucket: `rate` messages per second, bursts of twice that.
#[derive(Debug, Clone)]
pub struct RateLimit {
    rate_per_s: u32,
    tokens: f64,
    last: std::time::Instant,
}

impl RateLimit {
    /// A full bucket for `rate_per_s` messages per second.
    pub fn new(rate_per_s: u32) -> Self {
        Self {
            rate_per_s,
            tokens: f64::from(rate_per_s) * 2.0,
            last: std::time::Instant::now(),
        }
    }

    /// Takes one message's token at `now`; `Err` when the bucket is empty.
    pub fn take(&mut self, now: std::time::Instant) -> Result<(), Refused> {
        let rate = f64::from(self.rate_per_s);
        let dt = now.saturating_duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + dt * rate).min(rate * 2.0);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            Ok(())
        } else {
            Err(Refused::Flood(self.rate_per_s))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_and_acks_parse() {
        assert_eq!(
            parse(r#"{"type":"ack","frame":12}"#),
            Ok(ClientMsg::Ack(12))
        );
        let m = parse(r#"{"type":"pointer","n":3,"kind":"down","x":10,"y":20.5,"button":0}"#);
        assert_eq!(
            m,
            Ok(ClientMsg::Input(Input {
                n: 3,
                what: InputKind::Pointer {
                    kind: PointerKind::Down,
                    x: 10.0,
                    y: 20.5,
                    button: 0
                },
                mods: Mods::default()
            }))
        );
        assert!(
            parse(r#"{"type":"key","n":4,"key":"ArrowLeft","down":true,"mods":{"shift":true}}"#)
                .is_ok()
        );
        assert!(parse(r#"{"type":"wheel","n":5,"x":1,"y":2,"dx":0,"dy":-120}"#).is_ok());
    }

    #[test]
    fn bad_messages_are_refused_with_their_reason() {
        assert!(matches!(parse("{not json"), Err(Refused::Malformed(_))));
        assert!(matches!(parse("[1,2]"), Err(Refused::Malformed(_))));
        assert_eq!(
            parse(r#"{"type":"launch","n":1}"#),
            Err(Refused::UnknownType("launch".into()))
        );
        assert!(matches!(
            parse(r#"{"type":"pointer","n":1,"kind":"down","x":1}"#),
            Err(Refused::Malformed(_))
        ));
        assert!(matches!(
            parse(r#"{"type":"pointer","n":1,"kind":"down","x":1,"y":2,"button":9}"#),
            Err(Refused::Malformed(_))
        ));
        assert!(matches!(
            parse(r#"{"type":"ack","frame":1,"extra":true}"#),
            Err(Refused::Malformed(_))
        ));
        let long = format!(
            r#"{{"type":"ack","frame":1,"pad":"{}"}}"#,
            "x".repeat(MAX_MESSAGE_BYTES)
        );
        assert!(matches!(parse(&long), Err(Refused::TooLong(_))));
        assert!(matches!(
            parse(r#"{"type":"key","n":1,"key":"","down":true}"#),
            Err(Refused::Malformed(_))
        ));
    }

    #[test]
    fn the_header_holds_its_numbers() {
        let h = frame_header(ImageKind::Png, 7, 9, 1.5);
        assert_eq!(&h[..4], FRAME_MAGIC);
        assert_eq!(h[4], 1);
        assert_eq!(u64::from_le_bytes(h[8..16].try_into().expect("8")), 7);
        assert_eq!(u64::from_le_bytes(h[16..24].try_into().expect("8")), 9);
        assert_eq!(f64::from_le_bytes(h[24..32].try_into().expect("8")), 1.5);
    }

    #[test]
    fn a_flood_runs_the_bucket_dry_and_it_refills() {
        let t0 = std::time::Instant::now();
        let mut r = RateLimit::new(10);
        r.last = t0;
        let ok = (0..100).filter(|_| r.take(t0).is_ok()).count();
        assert_eq!(ok, 20, "a burst of twice the rate");
        assert!(r.take(t0 + std::time::Duration::from_millis(150)).is_ok());
    }
}
