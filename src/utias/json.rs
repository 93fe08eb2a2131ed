//! A minimal JSON reader for the compact export (the crate has no JSON dependency on
//! native targets): objects, arrays, numbers, strings, booleans and null. Depth is
//! bounded, so hostile input gives an error, never a stack overflow.

use super::data::{err, Result};

#[derive(Debug, Clone, PartialEq)]
pub enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

const FILE: &str = "compact export";
const MAX_DEPTH: usize = 32;

impl Json {
    pub fn parse(text: &str) -> Result<Json> {
        let mut p = Parser { s: text.as_bytes(), i: 0 };
        let v = p.value(0)?;
        p.ws();
        if p.i != p.s.len() {
            return p.fail("trailing characters after the JSON value");
        }
        Ok(v)
    }
    pub fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(kv) => kv.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Json::Number(v) => Some(*v),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Json::String(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_array(&self) -> Option<&[Json]> {
        match self {
            Json::Array(a) => Some(a),
            _ => None,
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn fail<T>(&self, what: &str) -> Result<T> {
        err(FILE, 0, format!("{what} (at byte {})", self.i))
    }
    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\n' | b'\r' | b'\t') {
            self.i += 1;
        }
    }
    fn eat(&mut self, lit: &str) -> bool {
        if self.s[self.i..].starts_with(lit.as_bytes()) {
            self.i += lit.len();
            true
        } else {
            false
        }
    }
    fn value(&mut self, depth: usize) -> Result<Json> {
        if depth > MAX_DEPTH {
            return self.fail("nested too deeply");
        }
        self.ws();
        let Some(&c) = self.s.get(self.i) else { return self.fail("unexpected end of input") };
        match c {
            b'{' => {
                self.i += 1;
                let mut kv = Vec::new();
                self.ws();
                if self.eat("}") {
                    return Ok(Json::Object(kv));
                }
                loop {
                    self.ws();
                    let Json::String(k) = self.string()? else { unreachable!("string() returns a string") };
                    self.ws();
                    if !self.eat(":") {
                        return self.fail("expected `:`");
                    }
                    let v = self.value(depth + 1)?;
                    kv.push((k, v));
                    self.ws();
                    if self.eat(",") {
                        continue;
                    }
                    if self.eat("}") {
                        return Ok(Json::Object(kv));
                    }
                    return self.fail("expected `,` or `}`");
                }
            }
            b'[' => {
                self.i += 1;
                let mut a = Vec::new();
                self.ws();
                if self.eat("]") {
                    return Ok(Json::Array(a));
                }
                loop {
                    a.push(self.value(depth + 1)?);
                    self.ws();
                    if self.eat(",") {
                        continue;
                    }
                    if self.eat("]") {
                        return Ok(Json::Array(a));
                    }
                    return self.fail("expected `,` or `]`");
                }
            }
            b'"' => self.string(),
            b't' if self.eat("true") => Ok(Json::Bool(true)),
            b'f' if self.eat("false") => Ok(Json::Bool(false)),
            b'n' if self.eat("null") => Ok(Json::Null),
            _ => self.number(),
        }
    }
    fn string(&mut self) -> Result<Json> {
        if !self.eat("\"") {
            return self.fail("expected a string");
        }
        let start = self.i;
        // The export only writes plain ASCII keys and values; escapes are refused
        // rather than half-supported.
        while self.i < self.s.len() && self.s[self.i] != b'"' {
            if self.s[self.i] == b'\\' {
                return self.fail("escapes in strings are not supported");
            }
            self.i += 1;
        }
        if self.i >= self.s.len() {
            return self.fail("unterminated string");
        }
        let text = core::str::from_utf8(&self.s[start..self.i]).map_err(|_| super::data::UtiasError {
            file: FILE,
            line: 0,
            reason: "a string is not UTF-8".into(),
        })?;
        self.i += 1;
        Ok(Json::String(text.to_string()))
    }
    fn number(&mut self) -> Result<Json> {
        let start = self.i;
        while self.i < self.s.len() && matches!(self.s[self.i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E') {
            self.i += 1;
        }
        let text = core::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && !text.is_empty() => Ok(Json::Number(v)),
            _ => {
                self.i = start;
                self.fail("expected a value")
            }
        }
    }
}
