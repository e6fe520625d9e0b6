//! `.lcm` files as lcm-gen reads them: the parser of the grammar this crate's contract
//! uses, the checks lcm-gen makes, and lcm-gen's fingerprint of a type.
//!
//! `build.rs` includes this file (`#[path]`) to generate the Rust types of
//! `lcm/foresight.lcm` with their fingerprints, and the crate's unit tests include it to
//! check the parser and the fingerprints on small hand-written files: one implementation.
//!
//! The grammar: `package NAME;`, then `struct NAME { ... }` blocks of members
//! (`TYPE NAME;`, with any number of dimensions, `[N]` or `[MEMBER]`) and constants
//! (`const TYPE NAME = VALUE, ...;`), and `//` comments (a comment on the lines right
//! above an item or at the end of its line is its documentation). Anything else (block
//! comments, `enum`, types of other packages, several members in one declaration) is an
//! error naming its line. Beyond the grammar: known types, unique names, array sizes
//! declared before their array and of an integer type (as lcm-gen checks), and what the
//! Rust mapping of `build.rs` needs: a variable dimension only first, one array per size
//! member, and no type holding itself other than through a variable-length array.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// The primitive types, named (and hashed) as lcm-gen names them, and the Rust type each
/// is generated as.
pub(crate) const PRIMITIVES: [(&str, &str); 9] = [
    ("int8_t", "i8"),
    ("int16_t", "i16"),
    ("int32_t", "i32"),
    ("int64_t", "i64"),
    ("byte", "u8"),
    ("float", "f32"),
    ("double", "f64"),
    ("string", "String"),
    ("boolean", "bool"),
];
/// The types of an array's size member.
const SIZE_TYPES: [&str; 4] = ["int8_t", "int16_t", "int32_t", "int64_t"];
/// The types of a constant.
const CONST_TYPES: [&str; 6] = ["int8_t", "int16_t", "int32_t", "int64_t", "float", "double"];

/// A parsed `.lcm` file.
#[derive(Debug)]
pub struct File {
    pub package: Option<String>,
    /// In the file's order.
    pub structs: Vec<Struct>,
}

/// A `struct` block.
#[derive(Debug)]
pub struct Struct {
    pub name: String,
    pub line: usize,
    pub doc: Vec<String>,
    pub consts: Vec<Const>,
    /// In the file's order: the order on the wire.
    pub members: Vec<Member>,
}

/// One member of a struct.
#[derive(Debug)]
pub struct Member {
    pub name: String,
    pub ty: Ty,
    /// Outermost first, as written.
    pub dims: Vec<Dim>,
    pub line: usize,
    pub doc: Vec<String>,
}

/// A member's type.
#[derive(Debug, Clone, PartialEq)]
pub enum Ty {
    /// One of [`PRIMITIVES`].
    Primitive(String),
    /// A struct of the same file.
    Struct(String),
}

/// One dimension of an array member, as written (lcm-gen hashes the text).
#[derive(Debug, Clone, PartialEq)]
pub enum Dim {
    /// A fixed size: a positive decimal number (`double x[3]`).
    Const(String),
    /// A size given by an earlier member (`string ids[num_ids]`).
    Var(String),
}

/// A `const` of a struct.
#[derive(Debug)]
pub struct Const {
    pub name: String,
    /// One of `int8_t`, `int16_t`, `int32_t`, `int64_t`, `float`, `double`.
    pub ty: String,
    /// As written, checked to be a number of the type.
    pub value: String,
    pub line: usize,
    pub doc: Vec<String>,
}

/// Why a file is refused, and on which line (1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    pub line: usize,
    pub message: String,
}

impl Error {
    pub fn at(line: usize, message: impl Into<String>) -> Self {
        Self { line, message: message.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Punct(char),
    End,
}

impl fmt::Display for Tok {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Tok::Word(w) => write!(f, "`{w}`"),
            Tok::Punct(c) => write!(f, "`{c}`"),
            Tok::End => f.write_str("the end of the file"),
        }
    }
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    line: usize,
}

/// A `//` comment: its text, and whether code precedes it on its line.
struct Comment {
    text: String,
    trailing: bool,
}

fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn tokenize(text: &str) -> Result<(Vec<Token>, BTreeMap<usize, Comment>), Error> {
    let (mut tokens, mut comments) = (Vec::new(), BTreeMap::new());
    let mut last = 1;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last = line;
        let (code, comment) = match raw.find("//") {
            Some(at) => (&raw[..at], Some(raw[at + 2..].trim())),
            None => (raw, None),
        };
        if code.contains("/*") {
            return Err(Error::at(line, "block comments (`/* */`) are not supported: use `//`"));
        }
        let before = tokens.len();
        let chars: Vec<char> = code.chars().collect();
        let number_at = |j: usize| chars.get(j).is_some_and(|d| d.is_ascii_digit() || *d == '.');
        // Names, numbers and dotted names; a sign only before a digit (`-2`, `1e-3`).
        let word = |j: usize| {
            let c = chars[j];
            c.is_ascii_alphanumeric() || c == '_' || c == '.' || ((c == '-' || c == '+') && number_at(j + 1))
        };
        let mut k = 0;
        while k < chars.len() {
            let c = chars[k];
            if c.is_whitespace() {
                k += 1;
            } else if "{}[];=,".contains(c) {
                tokens.push(Token { tok: Tok::Punct(c), line });
                k += 1;
            } else if word(k) {
                let start = k;
                while k < chars.len() && word(k) {
                    k += 1;
                }
                tokens.push(Token { tok: Tok::Word(chars[start..k].iter().collect()), line });
            } else {
                return Err(Error::at(line, format!("unexpected character `{c}`")));
            }
        }
        if let Some(text) = comment {
            comments.insert(line, Comment { text: text.to_owned(), trailing: tokens.len() > before });
        }
    }
    tokens.push(Token { tok: Tok::End, line: last });
    Ok((tokens, comments))
}

struct Parser {
    tokens: Vec<Token>,
    at: usize,
    comments: BTreeMap<usize, Comment>,
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.tokens[self.at].tok
    }

    fn next(&mut self) -> Token {
        let t = self.tokens[self.at].clone();
        if t.tok != Tok::End {
            self.at += 1;
        }
        t
    }

    fn expect(&mut self, c: char) -> Result<(), Error> {
        let t = self.next();
        match t.tok {
            Tok::Punct(p) if p == c => Ok(()),
            other => Err(Error::at(t.line, format!("expected `{c}`, found {other}"))),
        }
    }

    fn word(&mut self, what: &str) -> Result<(String, usize), Error> {
        let t = self.next();
        match t.tok {
            Tok::Word(w) => Ok((w, t.line)),
            other => Err(Error::at(t.line, format!("expected {what}, found {other}"))),
        }
    }

    fn name(&mut self, what: &str) -> Result<(String, usize), Error> {
        let (w, line) = self.word(what)?;
        if !is_name(&w) {
            return Err(Error::at(line, format!("expected {what}, found `{w}`")));
        }
        Ok((w, line))
    }

    /// The comment lines right above `line`, then the comment at its end.
    fn doc(&self, line: usize) -> Vec<String> {
        let mut above: Vec<String> = (1..line)
            .rev()
            .map_while(|l| self.comments.get(&l).filter(|c| !c.trailing))
            .map(|c| c.text.clone())
            .collect();
        above.reverse();
        above.extend(self.comments.get(&line).filter(|c| c.trailing).map(|c| c.text.clone()));
        above
    }

    fn file(&mut self) -> Result<File, Error> {
        let mut package = None;
        if *self.peek() == Tok::Word("package".into()) {
            self.next();
            let (name, line) = self.word("a package name")?;
            if !name.split('.').all(is_name) {
                return Err(Error::at(line, format!("expected a package name, found `{name}`")));
            }
            self.expect(';')?;
            package = Some(name);
        }
        let mut structs = Vec::new();
        loop {
            let t = self.next();
            match t.tok {
                Tok::End => return Ok(File { package, structs }),
                Tok::Word(w) if w == "struct" => structs.push(self.structure(t.line)?),
                Tok::Word(w) if w == "package" => {
                    return Err(Error::at(t.line, "`package` only once, before the first struct"))
                }
                other => return Err(Error::at(t.line, format!("expected `struct`, found {other}"))),
            }
        }
    }

    fn structure(&mut self, line: usize) -> Result<Struct, Error> {
        let (name, _) = self.name("a struct name")?;
        self.expect('{')?;
        let mut s = Struct { name, line, doc: self.doc(line), consts: Vec::new(), members: Vec::new() };
        loop {
            let t = self.next();
            match t.tok {
                Tok::Punct('}') => return Ok(s),
                Tok::Word(w) if w == "const" => self.constants(&mut s.consts)?,
                Tok::Word(w) => s.members.push(self.member(w, t.line)?),
                other => return Err(Error::at(t.line, format!("expected a member or `}}`, found {other}"))),
            }
        }
    }

    fn member(&mut self, ty: String, line: usize) -> Result<Member, Error> {
        let ty = if PRIMITIVES.iter().any(|(lcm, _)| *lcm == ty) {
            Ty::Primitive(ty)
        } else if is_name(&ty) {
            Ty::Struct(ty)
        } else if ty.split('.').all(is_name) {
            return Err(Error::at(line, format!("`{ty}`: types of other packages are not supported")));
        } else {
            return Err(Error::at(line, format!("expected a type, found `{ty}`")));
        };
        let (name, _) = self.name("a member name")?;
        let mut dims = Vec::new();
        while *self.peek() == Tok::Punct('[') {
            self.next();
            let (size, at) = self.word("an array size")?;
            let positive = size.bytes().all(|b| b.is_ascii_digit()) && size.parse::<u32>().is_ok_and(|n| n > 0);
            dims.push(match size {
                s if positive => Dim::Const(s),
                s if is_name(&s) => Dim::Var(s),
                s => return Err(Error::at(at, format!("array size `{s}`: a positive decimal number or a member"))),
            });
            self.expect(']')?;
        }
        let t = self.next();
        match t.tok {
            Tok::Punct(';') => Ok(Member { name, ty, dims, line, doc: self.doc(line) }),
            Tok::Punct(',') => {
                Err(Error::at(t.line, format!("one member per declaration (`{name}` is followed by `,`)")))
            }
            other => Err(Error::at(t.line, format!("expected `;`, found {other}"))),
        }
    }

    fn constants(&mut self, out: &mut Vec<Const>) -> Result<(), Error> {
        let (ty, line) = self.word("a constant's type")?;
        if !CONST_TYPES.contains(&ty.as_str()) {
            return Err(Error::at(
                line,
                format!("`{ty}` constants are not supported (only {})", CONST_TYPES.join(", ")),
            ));
        }
        loop {
            let (name, line) = self.name("a constant's name")?;
            self.expect('=')?;
            let (value, at) = self.word("a constant's value")?;
            check_value(&ty, &value).map_err(|m| Error::at(at, m))?;
            out.push(Const { name, ty: ty.clone(), value, line, doc: self.doc(line) });
            let t = self.next();
            match t.tok {
                Tok::Punct(';') => return Ok(()),
                Tok::Punct(',') => continue,
                other => return Err(Error::at(t.line, format!("expected `,` or `;`, found {other}"))),
            }
        }
    }
}

fn check_value(ty: &str, value: &str) -> Result<(), String> {
    let ok = match ty {
        "int8_t" => value.parse::<i8>().is_ok(),
        "int16_t" => value.parse::<i16>().is_ok(),
        "int32_t" => value.parse::<i32>().is_ok(),
        "int64_t" => value.parse::<i64>().is_ok(),
        "float" => value.parse::<f32>().is_ok_and(f32::is_finite),
        _ => value.parse::<f64>().is_ok_and(f64::is_finite),
    };
    if ok {
        Ok(())
    } else {
        Err(format!("`{value}` is not a value of type `{ty}`"))
    }
}

/// Parses and checks a `.lcm` file.
pub fn parse(text: &str) -> Result<File, Error> {
    let (tokens, comments) = tokenize(text)?;
    let file = Parser { tokens, at: 0, comments }.file()?;
    check(&file)?;
    Ok(file)
}

fn check(file: &File) -> Result<(), Error> {
    let mut structs = BTreeSet::new();
    for s in &file.structs {
        if !structs.insert(s.name.as_str()) {
            return Err(Error::at(s.line, format!("struct `{}` is declared twice", s.name)));
        }
    }
    for s in &file.structs {
        let mut names = BTreeSet::new();
        for (name, line) in
            s.consts.iter().map(|c| (&c.name, c.line)).chain(s.members.iter().map(|m| (&m.name, m.line)))
        {
            if !names.insert(name.as_str()) {
                return Err(Error::at(line, format!("`{name}` is declared twice in `{}`", s.name)));
            }
        }
        let mut sized = BTreeMap::new();
        for (i, m) in s.members.iter().enumerate() {
            if let Ty::Struct(t) = &m.ty {
                if !structs.contains(t.as_str()) {
                    return Err(Error::at(m.line, format!("unknown type `{t}`")));
                }
            }
            for (k, dim) in m.dims.iter().enumerate() {
                let Dim::Var(n) = dim else { continue };
                let bad = |why: &str| Err(Error::at(m.line, format!("`{n}` sizes `{}` but {why}", m.name)));
                match s.members[..i].iter().find(|e| e.name == *n) {
                    None => return bad("is not a member declared before it"),
                    Some(e)
                        if !e.dims.is_empty()
                            || !matches!(&e.ty, Ty::Primitive(t) if SIZE_TYPES.contains(&t.as_str())) =>
                    {
                        return bad("is not an integer (int8_t, int16_t, int32_t or int64_t)")
                    }
                    Some(_) => {}
                }
                if k > 0 {
                    return bad("a variable dimension is supported only first");
                }
                if let Some(other) = sized.insert(n.as_str(), m.name.as_str()) {
                    return bad(&format!("sizes `{other}` too: one array per size member is supported"));
                }
            }
        }
    }
    check_no_self_holding(file)
}

/// No struct holds itself by value (directly, in a fixed array, or through other structs).
fn check_no_self_holding(file: &File) -> Result<(), Error> {
    let by_value = |name: &str| -> Vec<(&str, &Member)> {
        let members = file.structs.iter().filter(|s| s.name == name).flat_map(|s| &s.members);
        members
            .filter_map(|m| match &m.ty {
                Ty::Struct(t) if !m.dims.iter().any(|d| matches!(d, Dim::Var(_))) => Some((t.as_str(), m)),
                _ => None,
            })
            .collect()
    };
    for s in &file.structs {
        let (mut todo, mut seen) = (vec![s.name.as_str()], BTreeSet::new());
        while let Some(name) = todo.pop() {
            for (t, m) in by_value(name) {
                if t == s.name {
                    let why = "only a variable-length array may hold its own type";
                    return Err(Error::at(m.line, format!("`{}` holds itself through `{}` ({why})", s.name, m.name)));
                }
                if seen.insert(t) {
                    todo.push(t);
                }
            }
        }
    }
    Ok(())
}

/// lcm-gen's `v = ((v << 8) ^ (v >> 55)) + c`, on `int64_t` (arithmetic shift).
pub(crate) fn hash_update(v: i64, c: i64) -> i64 {
    ((v << 8) ^ (v >> 55)).wrapping_add(c)
}

/// lcm-gen's hash of a string: its length, then its bytes as `signed char`.
pub(crate) fn hash_string_update(mut v: i64, s: &str) -> i64 {
    v = hash_update(v, s.len() as i64);
    for b in s.bytes() {
        v = hash_update(v, i64::from(b as i8));
    }
    v
}

impl Struct {
    /// The struct's own hash (lcm-gen's `lcm_struct_hash`): names and primitive types of
    /// its members and their dimensions, not the names of nested types nor constants.
    pub(crate) fn base_hash(&self) -> u64 {
        let mut v: i64 = 0x1234_5678;
        for member in &self.members {
            v = hash_string_update(v, &member.name);
            if let Ty::Primitive(t) = &member.ty {
                v = hash_string_update(v, t);
            }
            v = hash_update(v, member.dims.len() as i64);
            for dim in &member.dims {
                let (mode, size) = match dim {
                    Dim::Const(s) => (0, s),
                    Dim::Var(s) => (1, s),
                };
                v = hash_update(v, mode);
                v = hash_string_update(v, size);
            }
        }
        v as u64
    }
}

impl File {
    /// The struct named `name`.
    pub fn get(&self, name: &str) -> Option<&Struct> {
        self.structs.iter().find(|s| s.name == name)
    }

    /// The fingerprint that leads every encoded message of `s`: its base hash plus the
    /// recursive hash of each nested member (a type already on the path counts 0), rotated
    /// left by one, as lcm-gen's `_get_hash_recursive`.
    pub fn fingerprint(&self, s: &Struct) -> u64 {
        self.hash_recursive(s, &mut Vec::new())
    }

    fn hash_recursive<'a>(&'a self, s: &'a Struct, parents: &mut Vec<&'a str>) -> u64 {
        if parents.contains(&s.name.as_str()) {
            return 0;
        }
        parents.push(&s.name);
        let mut h = s.base_hash();
        for member in &s.members {
            if let Ty::Struct(t) = &member.ty {
                let nested = self.get(t).expect("checked by parse: a struct of the file");
                h = h.wrapping_add(self.hash_recursive(nested, parents));
            }
        }
        parents.pop();
        h.rotate_left(1)
    }
}
