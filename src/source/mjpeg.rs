//! MJPEG over HTTP(S): `multipart/x-mixed-replace` streams as phone IP-camera apps, network
//! cameras and ffmpeg's `-f mpjpeg` server send them (and single-JPEG snapshot URLs, fetched
//! once per frame). The HTTP is ureq's (chunked bodies, redirects, `user:pass@` basic auth,
//! HTTPS through rustls on ring); this module parses the multipart body, sniffing it when the
//! server calls it something generic. A dropped stream is reported and reconnected with
//! back-off.

use super::{FrameSource, SourceError};
use crate::backoff::Backoff;
use image::RgbImage;
use std::io::{BufRead, BufReader, Read};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Largest frame accepted, bytes.
const MAX_FRAME_BYTES: usize = 32 << 20;

/// The response body, as a buffered reader.
type BodyRead = BufReader<ureq::BodyReader<'static>>;

enum Body {
    /// Parts separated by `--boundary`; `true` while the first boundary line has already been
    /// read (by the sniffing of a body with a generic content type).
    Multipart(String, bool),
    /// One image per request.
    Single,
}

/// An MJPEG (or snapshot) HTTP source.
pub struct MjpegSource {
    url: String,
    agent: ureq::Agent,
    reader: Option<BodyRead>,
    body: Body,
    backoff: Backoff,
    /// Reconnections after a dropped stream.
    pub reconnects: u32,
    /// The last error, in words.
    pub last_error: Option<String>,
    /// Give up after this many failed reconnects in a row.
    pub max_retries: u32,
    frames: u64,
}

impl std::fmt::Debug for MjpegSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MjpegSource")
            .field("url", &redacted(&self.url))
            .field("reconnects", &self.reconnects)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

/// The URL with any password replaced by `***` (for messages).
#[must_use]
pub fn redacted(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else {
        return url.to_string();
    };
    let host_end = rest.find('/').unwrap_or(rest.len());
    match rest[..host_end].rsplit_once('@') {
        Some((user, host)) => {
            let name = user.split_once(':').map_or(user, |(n, _)| n);
            format!("{scheme}://{name}:***@{host}{}", &rest[host_end..])
        }
        None => url.to_string(),
    }
}

/// An HTTP agent with timeouts for a camera on the local network (5 s to connect, to answer
/// and between reads) and rustls on ring for HTTPS; redirects followed (up to 5).
// rustls deprecates ring's provider for its lack of post-quantum key exchange; a camera on the
// local network does not need it, and aws-lc-rs (which has it) needs cmake to build.
#[allow(deprecated)]
fn agent() -> ureq::Agent {
    let tls = ureq::tls::TlsConfig::builder()
        .provider(ureq::tls::TlsProvider::Rustls)
        .unversioned_rustls_crypto_provider(Arc::new(rustls::crypto::ring::default_provider()))
        .build();
    let t = Some(Duration::from_secs(5));
    ureq::Agent::config_builder()
        .tls_config(tls)
        .timeout_connect(t)
        .timeout_recv_response(t)
        .timeout_per_read(t)
        .max_redirects(5)
        .user_agent("ballboy")
        .build()
        .into()
}

/// What an HTTP failure means, in words.
fn http_why(e: &ureq::Error) -> String {
    match e {
        ureq::Error::StatusCode(401) => {
            "answered 401 Unauthorized (give the user and password in the URL: \
             http://user:pass@host/…)"
                .into()
        }
        ureq::Error::StatusCode(c) => format!("answered HTTP {c}"),
        ureq::Error::TooManyRedirects => "too many redirects".into(),
        other => other.to_string(),
    }
}

impl MjpegSource {
    /// Connect and read the response headers.
    ///
    /// # Errors
    /// A bad URL, no connection, a non-200 answer or a body that is not an image stream.
    pub fn connect(url: &str) -> Result<Self, SourceError> {
        if !(url.starts_with("http://") || url.starts_with("https://"))
            || url.parse::<ureq::http::Uri>().is_err()
        {
            return Err(SourceError::BadSpec(redacted(url)));
        }
        let mut s = Self {
            url: url.to_string(),
            agent: agent(),
            reader: None,
            body: Body::Single,
            backoff: Backoff::new(0.2, 3.0),
            reconnects: 0,
            last_error: None,
            max_retries: 5,
            frames: 0,
        };
        s.open_stream()?;
        Ok(s)
    }

    fn net(&self, why: impl std::fmt::Display) -> SourceError {
        SourceError::Network {
            url: redacted(&self.url),
            why: why.to_string(),
        }
    }

    fn open_stream(&mut self) -> Result<(), SourceError> {
        let resp = self
            .agent
            .get(&self.url)
            .header("Accept", "multipart/x-mixed-replace, image/jpeg, */*")
            .call()
            .map_err(|e| self.net(http_why(&e)))?;
        let ctype = resp
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_string();
        let mut r = BufReader::new(resp.into_body().into_reader());
        self.body = body_kind(&ctype, &mut r).map_err(|why| self.net(why))?;
        self.reader = Some(r);
        Ok(())
    }

    /// Read one part's JPEG bytes from the open stream.
    fn read_part(&mut self) -> Result<Vec<u8>, String> {
        let r = self.reader.as_mut().ok_or("not connected")?;
        match &mut self.body {
            Body::Single => {
                let mut bytes = Vec::new();
                r.take(MAX_FRAME_BYTES as u64)
                    .read_to_end(&mut bytes)
                    .map_err(|e| e.to_string())?;
                self.reader = None;
                if bytes.is_empty() {
                    return Err("empty image".into());
                }
                Ok(bytes)
            }
            Body::Multipart(boundary, at_part) => {
                let marker = format!("--{boundary}");
                // Skip to the boundary line (unless the sniffing has just read it).
                let mut line = String::new();
                while !std::mem::take(at_part) {
                    line.clear();
                    let n = r.read_line(&mut line).map_err(|e| e.to_string())?;
                    if n == 0 {
                        return Err("the stream ended".into());
                    }
                    let l = line.trim_end();
                    if l == format!("{marker}--") {
                        return Err("the stream ended".into());
                    }
                    if l == marker {
                        break;
                    }
                    if line.len() > 4096 {
                        return Err("garbage between parts".into());
                    }
                }
                let headers = read_headers(r).map_err(|e| e.to_string())?;
                if let Some(n) =
                    header(&headers, "content-length").and_then(|v| v.trim().parse::<usize>().ok())
                {
                    if n > MAX_FRAME_BYTES {
                        return Err(format!("frame of {n} bytes is too large"));
                    }
                    let mut bytes = vec![0u8; n];
                    r.read_exact(&mut bytes).map_err(|e| e.to_string())?;
                    return Ok(bytes);
                }
                // No length: read up to the JPEG end marker.
                let mut bytes = Vec::new();
                let mut prev = 0u8;
                let mut b = [0u8; 1];
                loop {
                    r.read_exact(&mut b).map_err(|e| e.to_string())?;
                    bytes.push(b[0]);
                    if prev == 0xFF && b[0] == 0xD9 {
                        return Ok(bytes);
                    }
                    if bytes.len() > MAX_FRAME_BYTES {
                        return Err("frame too large".into());
                    }
                    prev = b[0];
                }
            }
        }
    }
}

/// How the body is framed: from its content type, or, when the server calls it something
/// generic (ffmpeg's `application/octet-stream` without `-content_type`), from its first bytes:
/// a JPEG's start marker, or a multipart boundary line (which is then read).
fn body_kind(ctype: &str, r: &mut impl BufRead) -> Result<Body, String> {
    let lower = ctype.to_ascii_lowercase();
    if lower.starts_with("multipart/") {
        let b = ctype
            .split(';')
            .find_map(|p| p.trim().strip_prefix("boundary="))
            .ok_or("multipart stream without a boundary")?;
        let b = b.trim_matches('"').trim_start_matches("--");
        return Ok(Body::Multipart(b.to_string(), false));
    }
    if lower.starts_with("image/") {
        return Ok(Body::Single);
    }
    let generic = lower.is_empty()
        || ["application/octet-stream", "binary/", "text/plain"]
            .iter()
            .any(|g| lower.starts_with(g));
    if !generic {
        return Err(format!("content type `{ctype}` is not an image stream"));
    }
    let head = r.fill_buf().map_err(|e| e.to_string())?;
    if head.starts_with(&[0xFF, 0xD8]) {
        return Ok(Body::Single);
    }
    if head.starts_with(b"--") || head.starts_with(b"\r\n--") {
        let mut line = String::new();
        while line.trim().is_empty() {
            line.clear();
            if r.read_line(&mut line).map_err(|e| e.to_string())? == 0 || line.len() > 200 {
                return Err("the stream ended before its first part".into());
            }
        }
        let b = line.trim().trim_start_matches("--");
        if !b.is_empty() {
            return Ok(Body::Multipart(b.to_string(), true));
        }
    }
    Err(format!(
        "content type `{ctype}` and a body that is neither a JPEG nor a multipart stream"
    ))
}

fn read_headers<R: BufRead>(r: &mut R) -> std::io::Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    let mut line = String::new();
    loop {
        line.clear();
        if r.read_line(&mut line)? == 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                "headers cut short",
            ));
        }
        let l = line.trim_end();
        if l.is_empty() {
            return Ok(out);
        }
        if let Some((k, v)) = l.split_once(':') {
            out.push((k.trim().to_ascii_lowercase(), v.trim().to_string()));
        }
        if out.len() > 100 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "too many headers",
            ));
        }
    }
}

fn header(h: &[(String, String)], name: &str) -> Option<String> {
    h.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
}

impl FrameSource for MjpegSource {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        let t0 = Instant::now();
        loop {
            if self.reader.is_none() {
                match self.open_stream() {
                    Ok(()) => self.backoff.succeeded(),
                    Err(e) => {
                        self.last_error = Some(e.to_string());
                        let now = t0.elapsed().as_secs_f64();
                        let wait = self.backoff.failed(now);
                        if self.backoff.failures > self.max_retries {
                            return Err(e);
                        }
                        std::thread::sleep(Duration::from_secs_f64(wait));
                        continue;
                    }
                }
            }
            match self.read_part() {
                Ok(bytes) => {
                    self.frames += 1;
                    return image::load_from_memory_with_format(&bytes, image::ImageFormat::Jpeg)
                        .map(|i| i.to_rgb8())
                        .map_err(|e| SourceError::Decode {
                            what: format!("frame {} of {}", self.frames, redacted(&self.url)),
                            why: e.to_string(),
                        });
                }
                Err(why) => {
                    // Dropped: say so, reconnect (with back-off) on the next turn of the loop.
                    if matches!(self.body, Body::Multipart(..)) || self.reader.is_some() {
                        self.reconnects += 1;
                    }
                    self.last_error = Some(format!("stream dropped ({why}); reconnecting"));
                    self.reader = None;
                    if matches!(self.body, Body::Single) && why != "empty image" {
                        continue;
                    }
                }
            }
        }
    }

    fn describe(&self) -> String {
        format!(
            "{} ({} frames, {} reconnects)",
            redacted(&self.url),
            self.frames,
            self.reconnects
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passwords_are_not_repeated() {
        assert_eq!(
            redacted("http://me:secret@cam:8080/video"),
            "http://me:***@cam:8080/video"
        );
        assert_eq!(redacted("https://cam/a@b"), "https://cam/a@b");
        assert_eq!(redacted("http://cam/feed"), "http://cam/feed");
    }

    #[test]
    fn refused_connection_is_an_error() {
        // A port nobody listens on (bound, then closed).
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = l.local_addr().unwrap().port();
        drop(l);
        let e = MjpegSource::connect(&format!("http://127.0.0.1:{port}/")).unwrap_err();
        assert!(matches!(e, SourceError::Network { .. }), "{e}");
    }
}
