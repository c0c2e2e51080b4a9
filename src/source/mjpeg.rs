//! MJPEG over HTTP: `multipart/x-mixed-replace` streams as phone IP-camera apps and many network
//! cameras serve them (and single-JPEG snapshot URLs, fetched once per frame). Plain HTTP/1.1
//! over a `TcpStream`; a dropped stream is reported and reconnected with back-off.

use super::{FrameSource, SourceError};
use crate::backoff::Backoff;
use image::RgbImage;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

/// Largest frame accepted, bytes.
const MAX_FRAME_BYTES: usize = 32 << 20;

/// A parsed `http://host[:port]/path`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HttpUrl {
    /// Host name or address.
    pub host: String,
    /// Port (80 by default).
    pub port: u16,
    /// Path with query, starting with `/`.
    pub path: String,
}

impl HttpUrl {
    /// Parse.
    ///
    /// # Errors
    /// Not an `http://` URL.
    pub fn parse(url: &str) -> Result<Self, SourceError> {
        let bad = || SourceError::BadSpec(url.to_string());
        let rest = url.strip_prefix("http://").ok_or_else(bad)?;
        let (hostport, path) = match rest.find('/') {
            Some(i) => (&rest[..i], &rest[i..]),
            None => (rest, "/"),
        };
        let (host, port) = match hostport.rsplit_once(':') {
            Some((h, p)) => (h, p.parse::<u16>().map_err(|_| bad())?),
            None => (hostport, 80),
        };
        if host.is_empty() {
            return Err(bad());
        }
        Ok(Self {
            host: host.to_string(),
            port,
            path: path.to_string(),
        })
    }
}

enum Body {
    /// Parts separated by `--boundary`.
    Multipart(String),
    /// One image per request.
    Single,
}

/// An MJPEG (or snapshot) HTTP source.
pub struct MjpegSource {
    url: String,
    parsed: HttpUrl,
    reader: Option<BufReader<TcpStream>>,
    body: Body,
    backoff: Backoff,
    /// Reconnections after a dropped stream.
    pub reconnects: u32,
    /// The last error, in words.
    pub last_error: Option<String>,
    /// Give up after this many failed reconnects in a row.
    pub max_retries: u32,
    timeout: Duration,
    frames: u64,
}

impl std::fmt::Debug for MjpegSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MjpegSource")
            .field("url", &self.url)
            .field("reconnects", &self.reconnects)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

impl MjpegSource {
    /// Connect and read the response headers.
    ///
    /// # Errors
    /// A bad URL, no connection, a non-200 answer or a content type that is not an image stream.
    pub fn connect(url: &str) -> Result<Self, SourceError> {
        let parsed = HttpUrl::parse(url)?;
        let mut s = Self {
            url: url.to_string(),
            parsed,
            reader: None,
            body: Body::Single,
            backoff: Backoff::new(0.2, 3.0),
            reconnects: 0,
            last_error: None,
            max_retries: 5,
            timeout: Duration::from_secs(5),
            frames: 0,
        };
        s.open_stream()?;
        Ok(s)
    }

    fn net(&self, why: impl std::fmt::Display) -> SourceError {
        SourceError::Network {
            url: self.url.clone(),
            why: why.to_string(),
        }
    }

    fn open_stream(&mut self) -> Result<(), SourceError> {
        let addr = (self.parsed.host.as_str(), self.parsed.port)
            .to_socket_addrs()
            .map_err(|e| self.net(format!("cannot resolve {}: {e}", self.parsed.host)))?
            .next()
            .ok_or_else(|| self.net("no address"))?;
        let stream = TcpStream::connect_timeout(&addr, self.timeout).map_err(|e| self.net(e))?;
        stream
            .set_read_timeout(Some(self.timeout))
            .map_err(|e| self.net(e))?;
        let mut w = stream.try_clone().map_err(|e| self.net(e))?;
        write!(
            w,
            "GET {} HTTP/1.1\r\nHost: {}\r\nUser-Agent: ballboy\r\nAccept: multipart/x-mixed-replace, image/jpeg\r\nConnection: close\r\n\r\n",
            self.parsed.path, self.parsed.host
        )
        .map_err(|e| self.net(e))?;
        let mut r = BufReader::new(stream);
        let mut status = String::new();
        r.read_line(&mut status).map_err(|e| self.net(e))?;
        let code = status.split_whitespace().nth(1).unwrap_or("");
        if code != "200" {
            return Err(self.net(format!("answered `{}`", status.trim())));
        }
        let headers = read_headers(&mut r).map_err(|e| self.net(e))?;
        let ctype = header(&headers, "content-type").unwrap_or_default();
        let lower = ctype.to_ascii_lowercase();
        self.body = if lower.starts_with("multipart/") {
            let b = ctype
                .split(';')
                .filter_map(|p| p.trim().strip_prefix("boundary="))
                .next()
                .ok_or_else(|| self.net("multipart stream without a boundary"))?;
            Body::Multipart(b.trim_matches('"').trim_start_matches("--").to_string())
        } else if lower.starts_with("image/") {
            Body::Single
        } else {
            return Err(self.net(format!("content type `{ctype}` is not an image stream")));
        };
        self.reader = Some(r);
        Ok(())
    }

    /// Read one part's JPEG bytes from the open stream.
    fn read_part(&mut self) -> Result<Vec<u8>, String> {
        let r = self.reader.as_mut().ok_or("not connected")?;
        match &self.body {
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
            Body::Multipart(boundary) => {
                let marker = format!("--{boundary}");
                // Skip to the boundary line.
                let mut line = String::new();
                loop {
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
                            what: format!("frame {} of {}", self.frames, self.url),
                            why: e.to_string(),
                        });
                }
                Err(why) => {
                    // Dropped: say so, reconnect (with back-off) on the next turn of the loop.
                    if matches!(self.body, Body::Multipart(_)) || self.reader.is_some() {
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
            self.url, self.frames, self.reconnects
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_urls() {
        assert_eq!(
            HttpUrl::parse("http://192.168.1.5:8080/video?x=1").unwrap(),
            HttpUrl {
                host: "192.168.1.5".into(),
                port: 8080,
                path: "/video?x=1".into()
            }
        );
        assert_eq!(HttpUrl::parse("http://cam").unwrap().port, 80);
        assert!(HttpUrl::parse("http://:80/").is_err());
        assert!(HttpUrl::parse("http://h:notaport/").is_err());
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
