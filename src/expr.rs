//! Path coordinates written as expressions in `w` (the virtual coordinate ω),
//! with exact first and second derivatives by forward-mode automatic
//! differentiation on second-order jets.
//!
//! A [`Jet`] carries (g, g', g'') of a function of ω. Products follow Leibniz,
//! (ab)'' = a''b + 2a'b' + ab''; a unary function h composes by Faà di Bruno,
//! (h∘g)' = h'(g) g', (h∘g)'' = h''(g) g'² + h'(g) g''. No finite differences.
//!
//! Grammar (usual precedence, `^` right-associative and above unary minus):
//! `expr := term (('+'|'-') term)*`, `term := unary (('*'|'/') unary)*`,
//! `unary := '-' unary | power`, `power := atom ('^' unary)?`,
//! `atom := number | name | name '(' expr ')' | '(' expr ')'`.
//! Names: `w`, `pi`, `e`, and the path's parameters. Functions: sin cos tan
//! sinh cosh tanh exp ln sqrt atan. `abs`, `min`, `max` are refused: paths must be C².

use std::collections::BTreeMap;

/// Value and first two derivatives of a scalar function of ω.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl Jet {
    pub const fn constant(v: f64) -> Self {
        Jet { v, d: 0.0, dd: 0.0 }
    }
    /// The independent variable ω itself.
    pub const fn variable(w: f64) -> Self {
        Jet { v: w, d: 1.0, dd: 0.0 }
    }
    /// Compose with a scalar function h given h(v), h'(v), h''(v).
    #[inline]
    fn chain(self, h: f64, h1: f64, h2: f64) -> Self {
        Jet {
            v: h,
            d: h1 * self.d,
            dd: h2 * self.d * self.d + h1 * self.dd,
        }
    }
    #[inline]
    pub fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline]
    pub fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    pub fn tan(self) -> Self {
        let t = self.v.tan();
        let s2 = 1.0 + t * t;
        self.chain(t, s2, 2.0 * t * s2)
    }
    pub fn sinh(self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(s, c, s)
    }
    pub fn cosh(self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(c, s, c)
    }
    pub fn tanh(self) -> Self {
        let t = self.v.tanh();
        let s2 = 1.0 - t * t;
        self.chain(t, s2, -2.0 * t * s2)
    }
    pub fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e, e)
    }
    pub fn ln(self) -> Self {
        let x = self.v;
        self.chain(x.ln(), 1.0 / x, -1.0 / (x * x))
    }
    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    pub fn atan(self) -> Self {
        let x = self.v;
        let q = 1.0 / (1.0 + x * x);
        self.chain(x.atan(), q, -2.0 * x * q * q)
    }
    pub fn recip(self) -> Self {
        let x = self.v;
        let r = 1.0 / x;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
    /// self^p for a constant p (integer p accepts negative bases).
    pub fn powf(self, p: f64) -> Self {
        let x = self.v;
        if p == 0.0 {
            return Jet::constant(1.0);
        }
        if p == 1.0 {
            return self;
        }
        let (h, h1, h2) = if p.fract() == 0.0 && p.abs() < 64.0 {
            let n = p as i32;
            (
                x.powi(n),
                p * x.powi(n - 1),
                if n == 2 { 2.0 } else { p * (p - 1.0) * x.powi(n - 2) },
            )
        } else {
            (x.powf(p), p * x.powf(p - 1.0), p * (p - 1.0) * x.powf(p - 2.0))
        };
        self.chain(h, h1, h2)
    }
    /// self^other for two jets: exp(other · ln self).
    pub fn pow(self, other: Jet) -> Self {
        if other.d == 0.0 && other.dd == 0.0 {
            self.powf(other.v)
        } else {
            (other * self.ln()).exp()
        }
    }
}

impl std::ops::Add for Jet {
    type Output = Jet;
    #[inline]
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}
impl std::ops::Sub for Jet {
    type Output = Jet;
    #[inline]
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}
impl std::ops::Neg for Jet {
    type Output = Jet;
    #[inline]
    fn neg(self) -> Jet {
        Jet {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}
impl std::ops::Mul for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}
impl std::ops::Mul<f64> for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, k: f64) -> Jet {
        Jet {
            v: self.v * k,
            d: self.d * k,
            dd: self.dd * k,
        }
    }
}
impl std::ops::Div for Jet {
    type Output = Jet;
    #[inline]
    fn div(self, o: Jet) -> Jet {
        if o.d == 0.0 && o.dd == 0.0 {
            self * (1.0 / o.v)
        } else {
            self * o.recip()
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Func {
    Sin,
    Cos,
    Tan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Sqrt,
    Atan,
}

impl Func {
    fn from_name(s: &str) -> Option<Func> {
        Some(match s {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "sinh" => Func::Sinh,
            "cosh" => Func::Cosh,
            "tanh" => Func::Tanh,
            "exp" => Func::Exp,
            "ln" | "log" => Func::Ln,
            "sqrt" => Func::Sqrt,
            "atan" => Func::Atan,
            _ => return None,
        })
    }
    fn apply(self, x: Jet) -> Jet {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
            Func::Tanh => x.tanh(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Sqrt => x.sqrt(),
            Func::Atan => x.atan(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Node {
    Const(f64),
    Var,
    Neg(Box<Node>),
    Add(Box<Node>, Box<Node>),
    Sub(Box<Node>, Box<Node>),
    Mul(Box<Node>, Box<Node>),
    Div(Box<Node>, Box<Node>),
    Pow(Box<Node>, Box<Node>),
    Call(Func, Box<Node>),
}

/// A parsed expression in `w`; evaluation allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    root: Node,
}

/// Where and why an expression failed to parse (column is 1-based).
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    pub col: usize,
    pub msg: String,
}

impl std::fmt::Display for ExprError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "at column {}: {}", self.col, self.msg)
    }
}

impl Expr {
    /// Parse `src`; `params` are named constants the expression may use.
    pub fn parse(src: &str, params: &BTreeMap<String, f64>) -> Result<Expr, ExprError> {
        let mut p = Parser {
            s: src.as_bytes(),
            i: 0,
            params,
            depth: 0,
        };
        let root = p.expr()?;
        p.skip_ws();
        if p.i < p.s.len() {
            return Err(p.err(format!("unexpected '{}'", p.s[p.i] as char)));
        }
        Ok(Expr { root: fold(root) })
    }

    /// (f, f', f'') at ω = w.
    #[inline]
    pub fn eval(&self, w: f64) -> Jet {
        eval(&self.root, Jet::variable(w))
    }
}

fn eval(n: &Node, w: Jet) -> Jet {
    match n {
        Node::Const(c) => Jet::constant(*c),
        Node::Var => w,
        Node::Neg(a) => -eval(a, w),
        Node::Add(a, b) => eval(a, w) + eval(b, w),
        Node::Sub(a, b) => eval(a, w) - eval(b, w),
        Node::Mul(a, b) => eval(a, w) * eval(b, w),
        Node::Div(a, b) => eval(a, w) / eval(b, w),
        Node::Pow(a, b) => eval(a, w).pow(eval(b, w)),
        Node::Call(f, a) => f.apply(eval(a, w)),
    }
}

/// Fold constant sub-trees once, so evaluation only does work that depends on ω.
fn fold(n: Node) -> Node {
    let c = |n: &Node| {
        if let Node::Const(c) = n {
            Some(*c)
        } else {
            None
        }
    };
    match n {
        Node::Neg(a) => {
            let a = fold(*a);
            match c(&a) {
                Some(x) => Node::Const(-x),
                None => Node::Neg(Box::new(a)),
            }
        }
        Node::Add(a, b) => bin(fold(*a), fold(*b), Node::Add, |x, y| x + y),
        Node::Sub(a, b) => bin(fold(*a), fold(*b), Node::Sub, |x, y| x - y),
        Node::Mul(a, b) => bin(fold(*a), fold(*b), Node::Mul, |x, y| x * y),
        Node::Div(a, b) => bin(fold(*a), fold(*b), Node::Div, |x, y| x / y),
        Node::Pow(a, b) => bin(fold(*a), fold(*b), Node::Pow, f64::powf),
        Node::Call(f, a) => {
            let a = fold(*a);
            match c(&a) {
                Some(x) => Node::Const(f.apply(Jet::constant(x)).v),
                None => Node::Call(f, Box::new(a)),
            }
        }
        other => other,
    }
}

fn bin(a: Node, b: Node, mk: fn(Box<Node>, Box<Node>) -> Node, op: fn(f64, f64) -> f64) -> Node {
    match (&a, &b) {
        (Node::Const(x), Node::Const(y)) => Node::Const(op(*x, *y)),
        _ => mk(Box::new(a), Box::new(b)),
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    params: &'a BTreeMap<String, f64>,
    depth: usize,
}

/// Deepest nesting accepted (parser, folding and evaluation recurse).
const MAX_DEPTH: usize = 200;

impl Parser<'_> {
    fn err(&self, msg: String) -> ExprError {
        ExprError { col: self.i + 1, msg }
    }
    fn skip_ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.i).copied()
    }
    fn expr(&mut self) -> Result<Node, ExprError> {
        let mut a = self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.i += 1;
            let b = self.term()?;
            a = if c == b'+' {
                Node::Add(a.into(), b.into())
            } else {
                Node::Sub(a.into(), b.into())
            };
        }
        Ok(a)
    }
    fn term(&mut self) -> Result<Node, ExprError> {
        let mut a = self.unary()?;
        while let Some(c @ (b'*' | b'/')) = self.peek() {
            self.i += 1;
            let b = self.unary()?;
            a = if c == b'*' {
                Node::Mul(a.into(), b.into())
            } else {
                Node::Div(a.into(), b.into())
            };
        }
        Ok(a)
    }
    fn unary(&mut self) -> Result<Node, ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err(format!("nested deeper than {MAX_DEPTH} levels")));
        }
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }
    fn unary_inner(&mut self) -> Result<Node, ExprError> {
        match self.peek() {
            Some(b'-') => {
                self.i += 1;
                Ok(Node::Neg(self.unary()?.into()))
            }
            Some(b'+') => {
                self.i += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }
    fn power(&mut self) -> Result<Node, ExprError> {
        let a = self.atom()?;
        if self.peek() == Some(b'^') {
            self.i += 1;
            let b = self.unary()?;
            return Ok(Node::Pow(a.into(), b.into()));
        }
        Ok(a)
    }
    fn atom(&mut self) -> Result<Node, ExprError> {
        match self.peek() {
            None => Err(self.err("expression ends where a number, name or '(' was expected".into())),
            Some(b'(') => {
                self.i += 1;
                let e = self.expr()?;
                if self.peek() != Some(b')') {
                    return Err(self.err("expected ')'".into()));
                }
                self.i += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_digit() || self.s[self.i] == b'.') {
                    self.i += 1;
                }
                if self.i < self.s.len() && (self.s[self.i] == b'e' || self.s[self.i] == b'E') {
                    let save = self.i;
                    self.i += 1;
                    if self.i < self.s.len() && (self.s[self.i] == b'+' || self.s[self.i] == b'-') {
                        self.i += 1;
                    }
                    if self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                        while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                            self.i += 1;
                        }
                    } else {
                        self.i = save;
                    }
                }
                let txt = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                txt.parse::<f64>().map(Node::Const).map_err(|_| ExprError {
                    col: start + 1,
                    msg: format!("'{txt}' is not a number"),
                })
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_') {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                let col = start + 1;
                if self.peek() == Some(b'(') {
                    let Some(f) = Func::from_name(name) else {
                        let hint = if matches!(name, "abs" | "min" | "max" | "floor" | "ceil" | "sign") {
                            " (paths must be C²; non-smooth functions are refused)"
                        } else {
                            ""
                        };
                        return Err(ExprError {
                            col,
                            msg: format!(
                                "unknown function '{name}'{hint}; allowed: sin cos tan sinh cosh tanh exp ln sqrt atan"
                            ),
                        });
                    };
                    self.i += 1;
                    let a = self.expr()?;
                    if self.peek() != Some(b')') {
                        return Err(self.err(format!("expected ')' closing {name}(")));
                    }
                    self.i += 1;
                    return Ok(Node::Call(f, a.into()));
                }
                match name {
                    "w" => Ok(Node::Var),
                    "pi" => Ok(Node::Const(std::f64::consts::PI)),
                    "e" => Ok(Node::Const(std::f64::consts::E)),
                    _ => match self.params.get(name) {
                        Some(v) => Ok(Node::Const(*v)),
                        None => {
                            let mut known = vec!["w".to_string(), "pi".into(), "e".into()];
                            known.extend(self.params.keys().cloned());
                            Err(ExprError {
                                col,
                                msg: format!("unknown name '{name}'; known names: {}", known.join(", ")),
                            })
                        }
                    },
                }
            }
            Some(c) => Err(self.err(format!("unexpected '{}'", c as char))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Expr {
        Expr::parse(s, &BTreeMap::new()).unwrap()
    }

    #[test]
    fn derivatives_match_closed_forms() {
        let w = 0.7_f64;
        let j = p("0.8*cos(w)*sin(w)/(1+0.3*sin(w)^2)").eval(w);
        let d = 1.0 + 0.3 * w.sin().powi(2);
        assert!((j.v - 0.8 * w.cos() * w.sin() / d).abs() < 1e-15);
        let j = p("exp(2*w) - w^3").eval(w);
        assert!((j.d - (2.0 * (2.0 * w).exp() - 3.0 * w * w)).abs() < 1e-12);
        assert!((j.dd - (4.0 * (2.0 * w).exp() - 6.0 * w)).abs() < 1e-12);
        let j = p("sqrt(1+w^2)").eval(w);
        let s = (1.0 + w * w).sqrt();
        assert!((j.d - w / s).abs() < 1e-14);
        assert!((j.dd - 1.0 / (s * s * s)).abs() < 1e-14);
    }

    #[test]
    fn precedence_and_unary_minus() {
        assert_eq!(p("-2^2").eval(0.0).v, -4.0);
        assert_eq!(p("2^3^2").eval(0.0).v, 512.0);
        assert_eq!(p("1 - 2 - 3").eval(0.0).v, -4.0);
        assert_eq!(p("2*3+4/2").eval(0.0).v, 8.0);
        assert_eq!(p("1e-3*1E2").eval(0.0).v, 0.1);
    }

    #[test]
    fn errors_name_the_column() {
        let e = Expr::parse("cos(w) + q", &BTreeMap::new()).unwrap_err();
        assert_eq!(e.col, 10);
        assert!(e.msg.contains("unknown name 'q'"));
        let e = Expr::parse("abs(w)", &BTreeMap::new()).unwrap_err();
        assert!(e.msg.contains("C²"));
        assert!(Expr::parse("cos(w", &BTreeMap::new()).is_err());
        assert!(Expr::parse("", &BTreeMap::new()).is_err());
        assert!(Expr::parse("w w", &BTreeMap::new()).is_err());
    }
}
