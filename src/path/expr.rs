//! Path coordinates written as expressions in `w` (the virtual coordinate ω),
//! with exact first and second derivatives by forward-mode automatic
//! differentiation on second-order jets (docs/model.md, "Paths").
//!
//! Covered: the grammar, parsing with constant folding, evaluation on jets, and naming
//! the first operation that leaves its domain. Not covered: the checks of the path
//! the coordinates make (`path::check`). Derivatives are exact to rounding: no finite
//! differences.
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
//!
//! The parser is shunting-yard with an explicit operator stack; it emits a postfix
//! tape, folding constant operands as it goes, and evaluation runs the tape on a value
//! stack. Nothing recurses, so chains of any length and nesting up to [`MAX_DEPTH`]
//! are safe; size is capped at [`MAX_TOKENS`]. Columns in errors count characters.

use std::collections::BTreeMap;

/// Value and first two derivatives of a scalar function of ω.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    /// g(ω).
    pub v: f64,
    /// dg/dω.
    pub d: f64,
    /// d²g/dω².
    pub dd: f64,
}

impl Jet {
    /// A constant: zero derivatives.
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
    /// sin g.
    pub fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline]
    /// cos g.
    pub fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    /// tan g.
    pub fn tan(self) -> Self {
        let t = self.v.tan();
        let s2 = 1.0 + t * t;
        self.chain(t, s2, 2.0 * t * s2)
    }
    /// sinh g.
    pub fn sinh(self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(s, c, s)
    }
    /// cosh g.
    pub fn cosh(self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(c, s, c)
    }
    /// tanh g.
    pub fn tanh(self) -> Self {
        let t = self.v.tanh();
        let s2 = 1.0 - t * t;
        self.chain(t, s2, -2.0 * t * s2)
    }
    /// exp g.
    pub fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e, e)
    }
    /// ln g (not finite for g ≤ 0).
    pub fn ln(self) -> Self {
        let x = self.v;
        self.chain(x.ln(), 1.0 / x, -1.0 / (x * x))
    }
    /// √g (derivatives not finite at g = 0).
    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    /// atan g.
    pub fn atan(self) -> Self {
        let x = self.v;
        let q = 1.0 / (1.0 + x * x);
        self.chain(x.atan(), q, -2.0 * x * q * q)
    }
    /// 1/g.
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
    fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Tanh => "tanh",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
            Func::Atan => "atan",
        }
    }
    #[inline]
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

/// One instruction of the postfix tape: push a value, or pop operands and push the
/// result. The fused forms (a function of `w`, a constant operand on either side) save
/// stack traffic; they call the same [`Jet`] arithmetic, so results are bit-identical.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Const(f64),
    Var,
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Call(Func),
    /// f(w)
    CallVar(Func),
    /// x ∘ k with a constant right operand k
    AddK(f64),
    SubK(f64),
    MulK(f64),
    DivK(f64),
    PowK(f64),
    /// k ∘ x with a constant left operand k
    KAdd(f64),
    KSub(f64),
    KMul(f64),
    KDiv(f64),
    KPow(f64),
}

impl Op {
    /// Values popped.
    fn pops(self) -> usize {
        match self {
            Op::Const(_) | Op::Var | Op::CallVar(_) => 0,
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => 2,
            _ => 1,
        }
    }
    /// The plain operator and its operands, for a fused instruction applied to `x`.
    fn unfuse(self, x: &[Jet], w: Jet) -> (Op, Vec<Jet>) {
        let k = Jet::constant;
        match self {
            Op::CallVar(f) => (Op::Call(f), vec![w]),
            Op::AddK(c) => (Op::Add, vec![x[0], k(c)]),
            Op::SubK(c) => (Op::Sub, vec![x[0], k(c)]),
            Op::MulK(c) => (Op::Mul, vec![x[0], k(c)]),
            Op::DivK(c) => (Op::Div, vec![x[0], k(c)]),
            Op::PowK(c) => (Op::Pow, vec![x[0], k(c)]),
            Op::KAdd(c) => (Op::Add, vec![k(c), x[0]]),
            Op::KSub(c) => (Op::Sub, vec![k(c), x[0]]),
            Op::KMul(c) => (Op::Mul, vec![k(c), x[0]]),
            Op::KDiv(c) => (Op::Div, vec![k(c), x[0]]),
            Op::KPow(c) => (Op::Pow, vec![k(c), x[0]]),
            op => (op, x.to_vec()),
        }
    }
}

/// A parsed expression in `w`: a constant-folded postfix tape evaluated on a value
/// stack. Every stage (parse, fold, evaluation, drop) is a loop, so no shape of
/// expression can exhaust the call stack; evaluation of expressions whose stack fits
/// `INLINE_STACK` slots (all but pathological right-nested ones) allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    tape: Vec<Op>,
    /// 1-based character column of the source that each instruction comes from.
    cols: Vec<u32>,
    /// Deepest value stack the tape needs.
    stack: usize,
}

/// Where and why an expression failed to parse (column is 1-based, in characters).
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    /// 1-based character column of the problem.
    pub col: usize,
    /// What is wrong, for the user.
    pub msg: String,
}

impl std::fmt::Display for ExprError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "at column {}: {}", self.col, self.msg)
    }
}

/// Deepest nesting of parentheses (including a function's) accepted.
pub const MAX_DEPTH: usize = 200;

/// Most tokens (numbers, names, operators, parentheses) in one expression. Checking a
/// path evaluates it ~10⁵ times at one step per token: 1 000 tokens in each of three
/// coordinates keep `check` near a second, and leave room for ~100 Fourier terms.
pub const MAX_TOKENS: usize = 1000;

/// Value-stack slots evaluated without allocating.
const INLINE_STACK: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Name(&'a str),
    /// one of + - * / ^
    Sym(char),
    Open,
    Close,
}

/// Operators waiting on the parser's explicit stack.
#[derive(Clone, Copy, Debug)]
enum Pending {
    Bin(Op, u8, u32),
    Neg(u32),
    Paren(u32),
    Call(Func, u32),
}

/// Binding power: + − < * / < unary minus < ^ (right-associative).
fn prec(c: char) -> u8 {
    match c {
        '+' | '-' => 1,
        '*' | '/' => 2,
        _ => 4,
    }
}
const NEG_PREC: u8 = 3;

/// Character-based tokenizer: yields (token, 1-based column).
struct Lexer<'a> {
    src: &'a str,
    /// byte offset and character column of the next character
    i: usize,
    col: usize,
}

impl<'a> Lexer<'a> {
    fn peek_char(&self) -> Option<char> {
        self.src[self.i..].chars().next()
    }
    fn bump(&mut self) {
        if let Some(c) = self.peek_char() {
            self.i += c.len_utf8();
            self.col += 1;
        }
    }
    fn next(&mut self) -> Result<Option<(Tok<'a>, usize)>, ExprError> {
        while matches!(self.peek_char(), Some(c) if c.is_whitespace()) {
            self.bump();
        }
        let Some(c) = self.peek_char() else { return Ok(None) };
        let (start, col) = (self.i, self.col);
        let tok = match c {
            '+' | '-' | '*' | '/' | '^' => {
                self.bump();
                Tok::Sym(c)
            }
            '(' => {
                self.bump();
                Tok::Open
            }
            ')' => {
                self.bump();
                Tok::Close
            }
            c if c.is_ascii_digit() || c == '.' => {
                while matches!(self.peek_char(), Some(c) if c.is_ascii_digit() || c == '.') {
                    self.bump();
                }
                if matches!(self.peek_char(), Some('e' | 'E')) {
                    let save = (self.i, self.col);
                    self.bump();
                    if matches!(self.peek_char(), Some('+' | '-')) {
                        self.bump();
                    }
                    if matches!(self.peek_char(), Some(c) if c.is_ascii_digit()) {
                        while matches!(self.peek_char(), Some(c) if c.is_ascii_digit()) {
                            self.bump();
                        }
                    } else {
                        (self.i, self.col) = save;
                    }
                }
                let txt = &self.src[start..self.i];
                match txt.parse::<f64>() {
                    Ok(x) if x.is_finite() => Tok::Num(x),
                    Ok(_) => {
                        return Err(ExprError {
                            col,
                            msg: format!("the number '{txt}' is too large (|x| ≤ {:e})", f64::MAX),
                        })
                    }
                    Err(_) => {
                        return Err(ExprError {
                            col,
                            msg: format!("'{txt}' is not a number"),
                        })
                    }
                }
            }
            c if c.is_ascii_alphabetic() || c == '_' => {
                while matches!(self.peek_char(), Some(c) if c.is_ascii_alphanumeric() || c == '_') {
                    self.bump();
                }
                Tok::Name(&self.src[start..self.i])
            }
            c => {
                let hint = if c.is_alphabetic() {
                    " (names are ASCII letters, digits and '_'; write w for ω)"
                } else {
                    ""
                };
                return Err(ExprError {
                    col,
                    msg: format!("unexpected character '{c}'{hint}"),
                });
            }
        };
        Ok(Some((tok, col)))
    }
}

/// Builds the tape, folding constant operands as each instruction is emitted.
struct Emitter {
    tape: Vec<Op>,
    cols: Vec<u32>,
    /// tape index where each value now on the (compile-time) stack begins
    starts: Vec<usize>,
    stack: usize,
}

impl Emitter {
    fn push_value(&mut self, op: Op, col: u32) {
        self.starts.push(self.tape.len());
        self.tape.push(op);
        self.cols.push(col);
        self.stack = self.stack.max(self.starts.len());
    }
    /// The constant of a stack value that is a single `Const` instruction.
    fn constant(&self, value: usize) -> Option<f64> {
        let s = self.starts[value];
        let end = self.starts.get(value + 1).copied().unwrap_or(self.tape.len());
        match (end - s, self.tape[s]) {
            (1, Op::Const(c)) => Some(c),
            _ => None,
        }
    }
    /// Emit an operator; constant operands fold (as the tree folding did: f64
    /// arithmetic, `powf`, functions on constant jets). A non-finite result from finite
    /// constants is a domain error in the source.
    fn push_op(&mut self, op: Op, col: u32) -> Result<(), ExprError> {
        let n = self.starts.len();
        let unary = matches!(op, Op::Neg | Op::Call(_));
        let (a, b) = if unary { (n - 1, n - 1) } else { (n - 2, n - 1) };
        let (ka, kb) = (self.constant(a), self.constant(b));
        let folded = match (unary, ka, kb) {
            (true, Some(x), _) => Some(match op {
                Op::Call(f) => f.apply(Jet::constant(x)).v,
                _ => -x,
            }),
            (false, Some(x), Some(y)) => Some(match op {
                Op::Add => x + y,
                Op::Sub => x - y,
                Op::Mul => x * y,
                Op::Div => x / y,
                _ => x.powf(y),
            }),
            _ => None,
        };
        let start = self.starts[a];
        if let Some(v) = folded {
            if !v.is_finite() {
                let what = match op {
                    Op::Div => "a division by zero".to_string(),
                    Op::Pow => "a power that is not a real number".to_string(),
                    Op::Call(f) => format!("{}() outside its domain", f.name()),
                    _ => "an overflow".to_string(),
                };
                return Err(ExprError {
                    col: col as usize,
                    msg: format!("the constant part here is {v}: {what}"),
                });
            }
            let c = self.cols[start].min(col);
            self.tape.truncate(start);
            self.cols.truncate(start);
            self.starts.truncate(a);
            self.push_value(Op::Const(v), c);
            return Ok(());
        }
        self.starts.truncate(a + 1);
        if let Op::Call(f) = op {
            if self.tape.len() == start + 1 && self.tape[start] == Op::Var {
                self.tape[start] = Op::CallVar(f);
                self.cols[start] = col;
                return Ok(());
            }
        }
        let fused = match (op, ka, kb) {
            (Op::Add, _, Some(k)) => Some((Op::AddK(k), false)),
            (Op::Sub, _, Some(k)) => Some((Op::SubK(k), false)),
            (Op::Mul, _, Some(k)) => Some((Op::MulK(k), false)),
            (Op::Div, _, Some(k)) => Some((Op::DivK(k), false)),
            (Op::Pow, _, Some(k)) => Some((Op::PowK(k), false)),
            (Op::Add, Some(k), _) => Some((Op::KAdd(k), true)),
            (Op::Sub, Some(k), _) => Some((Op::KSub(k), true)),
            (Op::Mul, Some(k), _) => Some((Op::KMul(k), true)),
            (Op::Div, Some(k), _) => Some((Op::KDiv(k), true)),
            (Op::Pow, Some(k), _) => Some((Op::KPow(k), true)),
            _ => None,
        };
        match fused {
            Some((f, left)) => {
                if left {
                    // drop the constant in front of the other operand's code
                    self.tape.remove(start);
                    self.cols.remove(start);
                } else {
                    self.tape.pop();
                    self.cols.pop();
                }
                self.tape.push(f);
            }
            None => self.tape.push(op),
        }
        self.cols.push(col);
        Ok(())
    }
}

/// The parser's state between tokens.
struct Parser<'a> {
    lex: Lexer<'a>,
    out: Emitter,
    ops: Vec<Pending>,
    /// Open parentheses and calls.
    nesting: usize,
    tokens: usize,
    /// Whether the next token must start an operand (else an operator, ')' or the end).
    want_operand: bool,
    params: &'a BTreeMap<String, f64>,
}

impl<'a> Parser<'a> {
    /// A token where an operand is expected: a number, a name, '(', a unary sign.
    fn operand(&mut self, next: Option<(Tok<'a>, usize)>, col: u32, prev: &str) -> Result<(), ExprError> {
        match next {
            Some((Tok::Num(x), _)) => {
                self.out.push_value(Op::Const(x), col);
                self.want_operand = false;
            }
            Some((Tok::Name(name), _)) => self.name(name, col)?,
            Some((Tok::Open, _)) => {
                self.nesting += 1;
                if self.nesting > MAX_DEPTH {
                    return Err(ExprError {
                        col: col as usize,
                        msg: format!("nested deeper than {MAX_DEPTH} levels"),
                    });
                }
                self.ops.push(Pending::Paren(col));
            }
            Some((Tok::Sym('-'), _)) => self.ops.push(Pending::Neg(col)),
            Some((Tok::Sym('+'), _)) => {}
            Some((t, _)) => {
                return Err(ExprError {
                    col: col as usize,
                    msg: format!("unexpected {} where a number, name or '(' was expected", describe(&t)),
                })
            }
            None => {
                return Err(ExprError {
                    col: col as usize,
                    msg: if prev.is_empty() {
                        "expression ends where a number, name or '(' was expected (the expression is empty)".into()
                    } else {
                        format!("expression ends after {prev} where a number, name or '(' was expected")
                    },
                })
            }
        }
        Ok(())
    }

    /// A name where an operand is expected: a function call if '(' follows, else w, pi,
    /// e or a parameter.
    fn name(&mut self, name: &str, col: u32) -> Result<(), ExprError> {
        let save = (self.lex.i, self.lex.col);
        if let Some((Tok::Open, _)) = self.lex.next()? {
            self.tokens += 1;
            let Some(f) = Func::from_name(name) else {
                let hint = if matches!(name, "abs" | "min" | "max" | "floor" | "ceil" | "sign") {
                    " (paths must be C²; non-smooth functions are refused)"
                } else {
                    ""
                };
                return Err(ExprError {
                    col: col as usize,
                    msg: format!(
                        "unknown function '{name}'{hint}; allowed: sin cos tan sinh cosh tanh exp ln sqrt atan"
                    ),
                });
            };
            self.nesting += 1;
            if self.nesting > MAX_DEPTH {
                return Err(ExprError {
                    col: col as usize,
                    msg: format!("nested deeper than {MAX_DEPTH} levels"),
                });
            }
            self.ops.push(Pending::Call(f, col));
        } else {
            (self.lex.i, self.lex.col) = save;
            let op = match name {
                "w" => Op::Var,
                "pi" => Op::Const(std::f64::consts::PI),
                "e" => Op::Const(std::f64::consts::E),
                _ => match self.params.get(name) {
                    Some(v) => Op::Const(*v),
                    None => {
                        let mut known = vec!["w".to_string(), "pi".into(), "e".into()];
                        known.extend(self.params.keys().cloned());
                        return Err(ExprError {
                            col: col as usize,
                            msg: format!("unknown name '{name}'; known names: {}", known.join(", ")),
                        });
                    }
                },
            };
            self.out.push_value(op, col);
            self.want_operand = false;
        }
        Ok(())
    }

    /// A token after an operand: an operator, ')', or the end. Ok(true) at the end of
    /// the input, with every pending operator emitted.
    fn operator(&mut self, next: Option<(Tok<'a>, usize)>, col: u32, prev: &str) -> Result<bool, ExprError> {
        match next {
            Some((Tok::Sym(c), _)) => {
                let p = prec(c);
                while let Some(&top) = self.ops.last() {
                    let tp = match top {
                        Pending::Bin(_, tp, _) => tp,
                        Pending::Neg(_) => NEG_PREC,
                        _ => break,
                    };
                    // `^` is right-associative: an equal `^` waits
                    if tp > p || (tp == p && c != '^') {
                        self.ops.pop();
                        pop_into(&mut self.out, top)?;
                    } else {
                        break;
                    }
                }
                let op = match c {
                    '+' => Op::Add,
                    '-' => Op::Sub,
                    '*' => Op::Mul,
                    '/' => Op::Div,
                    _ => Op::Pow,
                };
                self.ops.push(Pending::Bin(op, p, col));
                self.want_operand = true;
            }
            Some((Tok::Close, _)) => {
                loop {
                    match self.ops.pop() {
                        Some(Pending::Paren(_)) => break,
                        Some(Pending::Call(f, c)) => {
                            self.out.push_op(Op::Call(f), c)?;
                            break;
                        }
                        Some(top) => pop_into(&mut self.out, top)?,
                        None => {
                            return Err(ExprError {
                                col: col as usize,
                                msg: "unmatched ')'".into(),
                            })
                        }
                    }
                }
                self.nesting -= 1;
            }
            Some((t, _)) => {
                return Err(ExprError {
                    col: col as usize,
                    msg: format!(
                        "unexpected {} after {prev}: expected an operator (+ - * / ^) or ')'",
                        describe(&t)
                    ),
                })
            }
            None => {
                while let Some(top) = self.ops.pop() {
                    match top {
                        Pending::Paren(c) => {
                            return Err(ExprError {
                                col: col as usize,
                                msg: format!("expected ')' closing the '(' at column {c}"),
                            })
                        }
                        Pending::Call(f, c) => {
                            return Err(ExprError {
                                col: col as usize,
                                msg: format!("expected ')' closing {}( at column {c}", f.name()),
                            })
                        }
                        top => pop_into(&mut self.out, top)?,
                    }
                }
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// A value on which an operation left its domain (see [`Expr::domain_error`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DomainError {
    /// 1-based character column of the operation in the source.
    pub col: usize,
    /// Which operation left its domain, and how.
    pub msg: String,
}

impl Expr {
    /// Parse `src`; `params` are named constants the expression may use.
    ///
    /// Shunting-yard over the tokens with an explicit operator stack (no recursion, so
    /// depth is bounded by [`MAX_DEPTH`], not by the thread's stack), emitting the tape
    /// as it goes; at most [`MAX_TOKENS`] tokens.
    pub fn parse(src: &str, params: &BTreeMap<String, f64>) -> Result<Expr, ExprError> {
        let mut p = Parser {
            lex: Lexer { src, i: 0, col: 1 },
            out: Emitter {
                tape: Vec::new(),
                cols: Vec::new(),
                starts: Vec::new(),
                stack: 0,
            },
            ops: Vec::new(),
            nesting: 0,
            tokens: 0,
            want_operand: true,
            params,
        };
        // the previous token's text, for messages
        let mut prev = String::new();
        loop {
            let next = p.lex.next()?;
            if next.is_some() {
                p.tokens += 1;
                if p.tokens > MAX_TOKENS {
                    return Err(ExprError {
                        col: p.lex.col,
                        msg: format!(
                            "the expression has more than {MAX_TOKENS} tokens (numbers, names, operators, parentheses); the limit keeps checking and simulating the path fast: use fewer terms or named params"
                        ),
                    });
                }
            }
            let col = next.map_or(p.lex.col, |t| t.1) as u32;
            if p.want_operand {
                p.operand(next, col, &prev)?;
            } else if p.operator(next, col, &prev)? {
                break;
            }
            if let Some((t, _)) = next {
                prev = describe(&t);
            }
        }
        debug_assert_eq!(p.out.starts.len(), 1);
        Ok(Expr {
            tape: p.out.tape,
            cols: p.out.cols,
            stack: p.out.stack,
        })
    }

    /// (f, f', f'') at ω = w.
    #[inline]
    pub fn eval(&self, w: f64) -> Jet {
        if self.stack <= INLINE_STACK {
            let mut st = [Jet::constant(0.0); INLINE_STACK];
            run(&self.tape, Jet::variable(w), &mut st, 0)
        } else {
            let mut st = vec![Jet::constant(0.0); self.stack];
            run(&self.tape, Jet::variable(w), &mut st, 0)
        }
    }

    /// Instructions on the tape after folding (a measure of evaluation cost).
    pub fn len(&self) -> usize {
        self.tape.len()
    }

    /// Always false: an expression has at least one instruction.
    pub fn is_empty(&self) -> bool {
        self.tape.is_empty()
    }

    /// The first operation that turns finite operands into a non-finite value (or
    /// derivative) at ω = w, named with its column: `None` if every step is finite.
    pub fn domain_error(&self, w: f64) -> Option<DomainError> {
        let w = Jet::variable(w);
        let mut st: Vec<Jet> = Vec::with_capacity(self.stack);
        let fin = |j: &Jet| j.v.is_finite() && j.d.is_finite() && j.dd.is_finite();
        for (&op, &col) in self.tape.iter().zip(&self.cols) {
            let args = st.split_off(st.len() - op.pops());
            let mut buf = [Jet::constant(0.0); 2];
            buf[..args.len()].copy_from_slice(&args);
            let r = run(&[op], w, &mut buf, args.len());
            let (base, operands) = op.unfuse(&args, w);
            if operands.iter().all(fin) && !fin(&r) {
                return Some(DomainError {
                    col: col as usize,
                    msg: explain(base, &operands, &r),
                });
            }
            st.push(r);
        }
        None
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(x) => format!("number {x}"),
        Tok::Name(n) => format!("'{n}'"),
        Tok::Sym(c) => format!("'{c}'"),
        Tok::Open => "'('".into(),
        Tok::Close => "')'".into(),
    }
}

fn pop_into(out: &mut Emitter, p: Pending) -> Result<(), ExprError> {
    match p {
        Pending::Bin(op, _, c) => out.push_op(op, c),
        Pending::Neg(c) => out.push_op(Op::Neg, c),
        // parentheses are matched by the caller
        Pending::Paren(_) | Pending::Call(..) => Ok(()),
    }
}

/// Run `tape` on the value stack `st` whose first `sp` slots are already filled; the
/// result is the top of the stack.
#[inline]
fn run(tape: &[Op], w: Jet, st: &mut [Jet], mut sp: usize) -> Jet {
    let k = Jet::constant;
    macro_rules! bin {
        ($e:expr) => {{
            sp -= 1;
            let (a, b) = (st[sp - 1], st[sp]);
            st[sp - 1] = $e(a, b);
        }};
    }
    macro_rules! un {
        ($e:expr) => {{
            let x = st[sp - 1];
            st[sp - 1] = $e(x);
        }};
    }
    for op in tape {
        match *op {
            Op::Const(c) => {
                st[sp] = k(c);
                sp += 1;
            }
            Op::Var => {
                st[sp] = w;
                sp += 1;
            }
            Op::CallVar(f) => {
                st[sp] = f.apply(w);
                sp += 1;
            }
            Op::Add => bin!(|a, b| a + b),
            Op::Sub => bin!(|a, b| a - b),
            Op::Mul => bin!(|a, b| a * b),
            Op::Div => bin!(|a, b| a / b),
            Op::Pow => bin!(|a: Jet, b| a.pow(b)),
            Op::Neg => un!(|x: Jet| -x),
            Op::Call(f) => un!(|x| f.apply(x)),
            Op::AddK(c) => un!(|x| x + k(c)),
            Op::SubK(c) => un!(|x| x - k(c)),
            Op::MulK(c) => un!(|x| x * k(c)),
            Op::DivK(c) => un!(|x| x / k(c)),
            Op::PowK(c) => un!(|x: Jet| x.pow(k(c))),
            Op::KAdd(c) => un!(|x| k(c) + x),
            Op::KSub(c) => un!(|x| k(c) - x),
            Op::KMul(c) => un!(|x| k(c) * x),
            Op::KDiv(c) => un!(|x| k(c) / x),
            Op::KPow(c) => un!(|x| k(c).pow(x)),
        }
    }
    st[sp - 1]
}

fn explain(op: Op, a: &[Jet], r: &Jet) -> String {
    let which = if !r.v.is_finite() {
        "its value"
    } else if !r.d.is_finite() {
        "its first derivative"
    } else {
        "its second derivative"
    };
    match op {
        Op::Call(Func::Sqrt) if a[0].v < 0.0 => format!("sqrt of a negative number ({:.4e})", a[0].v),
        Op::Call(Func::Sqrt) => "sqrt at 0, where its derivative is infinite".into(),
        Op::Call(Func::Ln) if a[0].v < 0.0 => format!("ln of a negative number ({:.4e})", a[0].v),
        Op::Call(Func::Ln) => "ln of 0".into(),
        Op::Call(Func::Tan) => format!("tan at a pole (argument {:.6})", a[0].v),
        Op::Call(f) => format!("{}({:.4e}) overflows ({which} is not finite)", f.name(), a[0].v),
        Op::Div if a[1].v == 0.0 => "a division by zero".into(),
        Op::Pow if a[1].d == 0.0 && a[1].dd == 0.0 => {
            let (x, p) = (a[0].v, a[1].v);
            if x < 0.0 && p.fract() != 0.0 {
                format!("a fractional power ({p}) of a negative base ({x:.4e})")
            } else if x == 0.0 {
                format!("the power {p} of 0, where {which} is infinite")
            } else {
                format!("the power {p} of {x:.4e} overflows")
            }
        }
        Op::Pow if a[0].v <= 0.0 => format!(
            "a power with a varying exponent of a base ≤ 0 ({:.4e}); b^x needs b > 0",
            a[0].v
        ),
        _ => format!("an overflow ({which} is not finite)"),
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

    #[test]
    fn long_chains_are_loops_not_recursion() {
        // the longest left-deep chains the size limit allows, evaluated against closed forms
        let n = (MAX_TOKENS - 4) / 4;
        let e = p(&format!("cos(w){}", "+0.5*w".repeat(n)));
        let w = 0.3_f64;
        let j = e.eval(w);
        assert!((j.v - (w.cos() + 0.5 * n as f64 * w)).abs() < 1e-9);
        assert!((j.d - (-w.sin() + 0.5 * n as f64)).abs() < 1e-9);
        assert!((j.dd + w.cos()).abs() < 1e-12);
        let e = p(&format!("cos(w){}", "*1".repeat((MAX_TOKENS - 4) / 2)));
        assert_eq!(
            e.eval(w),
            Jet {
                v: w.cos(),
                d: -w.sin(),
                dd: -w.cos()
            }
        );
        // right-nested: the value stack outgrows the inline slots
        let k = 150;
        let e = p(&format!("{}w{}", "1+(".repeat(k), ")".repeat(k)));
        assert!(e.stack > INLINE_STACK);
        assert_eq!(
            e.eval(2.0),
            Jet {
                v: 2.0 + k as f64,
                d: 1.0,
                dd: 0.0
            }
        );
        let e = p(&format!("{}w", "-".repeat(501)));
        assert_eq!(e.eval(2.0).v, -2.0);
    }

    #[test]
    fn size_limit_is_an_error_naming_the_limit() {
        let big = format!("cos(w){}", "+0*w".repeat(100_000));
        let e = Expr::parse(&big, &BTreeMap::new()).unwrap_err();
        assert!(e.msg.contains(&format!("more than {MAX_TOKENS} tokens")), "{}", e.msg);
        let big = format!("cos(w){}", "*1".repeat(50_000));
        assert!(Expr::parse(&big, &BTreeMap::new()).is_err());
    }

    #[test]
    fn columns_count_characters() {
        let e = Expr::parse("cos(ω)", &BTreeMap::new()).unwrap_err();
        assert_eq!((e.col, e.msg.contains("unexpected character 'ω'")), (5, true), "{e}");
        let e = Expr::parse("ééé + q", &BTreeMap::new()).unwrap_err();
        assert_eq!(e.col, 1);
        let e = Expr::parse("1 + ω*q", &BTreeMap::new()).unwrap_err();
        assert_eq!(e.col, 5);
        // after a multi-byte character, later columns still count characters
        let mut params = BTreeMap::new();
        params.insert("a".to_string(), 1.0);
        let e = Expr::parse("a + a + q", &params).unwrap_err();
        assert_eq!(e.col, 9);
    }

    #[test]
    fn folding_and_fused_forms_match_the_plain_formulas() {
        let w = 1.1_f64;
        // 2*3 folds; k*x, x*k, k-x, x/k, k^x, x^k use constant operands
        let j = p("2*3*sin(w) - 1/(4 - cos(w)) + 2^w + w^3/5").eval(w);
        let v = 6.0 * w.sin() - 1.0 / (4.0 - w.cos()) + 2f64.powf(w) + w.powi(3) / 5.0;
        let d = 6.0 * w.cos() + w.sin() / (4.0 - w.cos()).powi(2) + 2f64.ln() * 2f64.powf(w) + 0.6 * w * w;
        assert!((j.v - v).abs() < 1e-13 && (j.d - d).abs() < 1e-12, "{j:?}");
        assert_eq!(p("2*3").len(), 1);
        assert!(Expr::parse("1/0 + w", &BTreeMap::new())
            .unwrap_err()
            .msg
            .contains("division by zero"));
        assert!(Expr::parse("sqrt(-1) + w", &BTreeMap::new()).is_err());
        assert!(Expr::parse("1e400*w", &BTreeMap::new())
            .unwrap_err()
            .msg
            .contains("too large"));
    }

    #[test]
    fn domain_errors_name_the_operation_and_column() {
        let e = p("(cos(w))^0.5");
        let d = e.domain_error(2.0).unwrap();
        assert_eq!(d.col, 9);
        assert!(d.msg.contains("fractional power (0.5) of a negative base"), "{}", d.msg);
        assert_eq!(e.domain_error(0.5), None);
        let d = p("1 + ln(sin(w))").domain_error(-1.0).unwrap();
        assert_eq!((d.col, d.msg.starts_with("ln of a negative")), (5, true), "{d:?}");
        assert!(p("sqrt(w)")
            .domain_error(-1.0)
            .unwrap()
            .msg
            .contains("sqrt of a negative"));
        assert!(p("1/(w-1)").domain_error(1.0).unwrap().msg.contains("division by zero"));
        assert!(p("exp(w)").domain_error(1000.0).unwrap().msg.contains("overflows"));
    }
}
