//! A self-contained `replay.html` of a run directory: one HTML file with the recorded
//! data inline and a small canvas player (no network, no external script or font).
//! It shows the pool and the path, each hull with its id and heading, current arrows,
//! contacts in red, a time slider, play/pause and speed, and a strip of the adjacent ω
//! gaps against the r–R band. `replay.html#play` starts playing at once at 64×.
//!
//! It reads a complete run directory only ([`RunData::load`]); it does not simulate.
//! Writing into a `String` (`write!`) cannot fail, so its result is ignored here.

use crate::error::Result;
use crate::output::rundir::RunData;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn arr(o: &mut String, v: impl Iterator<Item = f64>) {
    o.push('[');
    for (k, x) in v.enumerate() {
        if k > 0 {
            o.push(',');
        }
        num(o, x);
    }
    o.push(']');
}

/// A JSON number: 4 decimals where that stays finite, else the shortest form (ryu, e.g.
/// `1e308`); `null` for a non-finite value (never bare `inf` or `NaN`, invalid JSON).
fn num(o: &mut String, x: f64) {
    let r = (x * 1e4).round() / 1e4;
    if r.is_finite() {
        // writing into a String cannot fail
        let _ = write!(o, "{r}");
    } else if x.is_finite() {
        o.push_str(ryu::Buffer::new().format_finite(x));
    } else {
        o.push_str("null");
    }
}

/// Write `dir/replay.html` (the directory's manifest checked first, and updated);
/// returns its path.
pub fn write(dir: &Path) -> Result<PathBuf> {
    let d = RunData::load(dir)?;
    let w = &d.world;
    let n = d.robots;
    let mut j = String::with_capacity(64 * d.times.len() * n);
    // a string always encodes as JSON; the fallback is never taken
    let title = serde_json::to_string(&d.title()).unwrap_or_else(|_| "\"\"".into());
    // writing into a String cannot fail
    let _ = write!(j, "{{\"title\":{title},\"n\":{n},\"dim\":{},\"r\":", d.dim);
    num(&mut j, w.safety_radius);
    j.push_str(",\"R\":");
    num(&mut j, w.sensing_radius);
    j.push(',');
    j.push_str("\"t\":");
    arr(&mut j, d.times.iter().copied());
    let axes: &[(&str, usize)] = if d.dim == 3 {
        &[("x", 0), ("y", 1), ("z", 2)]
    } else {
        &[("x", 0), ("y", 1)]
    };
    for &(name, f) in axes {
        // writing into a String cannot fail
        let _ = write!(j, ",\"{name}\":");
        arr(&mut j, d.pos.iter().flat_map(|s| s.iter().map(move |p| p[f])));
    }
    j.push_str(",\"h\":");
    arr(&mut j, d.heading.iter().flatten().copied());
    j.push_str(",\"w\":");
    arr(&mut j, d.omega.iter().flatten().copied());
    j.push_str(",\"alive\":");
    arr(&mut j, d.alive.iter().flatten().map(|&a| if a { 1.0 } else { 0.0 }));
    let period = w.path.period().unwrap_or(crate::path::OPEN_SPAN);
    j.push_str(",\"path\":");
    arr(
        &mut j,
        (0..=600).flat_map(|k| {
            let p = w.path.eval(period * k as f64 / 600.0).f;
            [p[0], p[1], p[2]]
        }),
    );
    let (pool, outline, arrows) = match &w.plant {
        crate::world::Plant::Pool(p) => {
            let (x0, y0) = (p.center[0] - 0.5 * p.size[0], p.center[1] - 0.5 * p.size[1]);
            let mut a = Vec::new();
            for i in 0..9 {
                for k in 0..9 {
                    let q = [
                        x0 + p.size[0] * (i as f64 + 0.5) / 9.0,
                        y0 + p.size[1] * (k as f64 + 0.5) / 9.0,
                    ];
                    let mut v = [0.0; 2];
                    for c in &p.currents {
                        let (cv, _) = c.sample(q, 0.0, [0.0; 2]);
                        v[0] += cv[0];
                        v[1] += cv[1];
                    }
                    a.extend([q[0], q[1], v[0], v[1]]);
                }
            }
            (
                Some([x0, y0, x0 + p.size[0], y0 + p.size[1]]),
                p.vessel.outline.clone(),
                a,
            )
        }
        crate::world::Plant::Tank(_) | crate::world::Plant::SingleIntegrator => (None, vec![], vec![]),
    };
    j.push_str(",\"pool\":");
    match pool {
        Some(b) => arr(&mut j, b.into_iter()),
        None => j.push_str("null"),
    }
    j.push_str(",\"hull\":");
    arr(&mut j, outline.iter().flat_map(|q| [q[0], q[1]]));
    j.push_str(",\"arrows\":");
    arr(&mut j, arrows.into_iter());
    j.push_str(",\"contacts\":");
    let t_last = d.times[d.times.len() - 1];
    arr(
        &mut j,
        d.contacts
            .iter()
            .flat_map(|c| [c.a as f64, c.b as f64, c.start, c.end.unwrap_or(t_last)]),
    );
    j.push('}');
    // `</` inside a script would end it
    let j = j.replace("</", "<\\/");
    let html = TEMPLATE
        .replace("__DATA__", &j)
        .replace("__TITLE__", &html_escape(&d.title()));
    let mut st = crate::output::outdir::Staging::update(dir, "replay")?;
    st.write("replay.html", "replay", html.as_bytes())?;
    st.commit()?;
    Ok(dir.join("replay.html"))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

const TEMPLATE: &str = r##"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>platoon replay: __TITLE__</title>
<style>
body{font-family:system-ui,sans-serif;margin:8px;background:#fafafa}
#bar{display:flex;gap:8px;align-items:center;margin:6px 0}
canvas{background:#fff;border:1px solid #ccc;display:block}
#time{font-variant-numeric:tabular-nums;min-width:8em;display:inline-block}
</style></head><body>
<h3 id="title">__TITLE__</h3>
<canvas id="view" width="760" height="560"></canvas>
<canvas id="strip" width="760" height="140"></canvas>
<div id="bar"><button id="play">play</button>
<input id="slider" type="range" min="0" value="0" style="flex:1">
<label>speed <select id="speed"><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option><option>4</option><option>8</option><option>16</option><option>64</option></select></label>
<label id="viewsel">view <select id="plane"><option value="xy">top (x, y)</option><option value="xz">side (x, z)</option><option value="yz">side (y, z)</option></select></label>
<span id="time">t = 0.00 s</span></div>
<script>
const D=__DATA__;
const K=D.t.length,N=D.n,view=document.getElementById('view'),strip=document.getElementById('strip');
const cv=view.getContext('2d'),cs=strip.getContext('2d'),slider=document.getElementById('slider');
slider.max=K-1;
const tEnd=D.t[K-1];
let A='x',B='y',x0,x1,y0,y1,sc,cx,cy;
const comp={x:0,y:1,z:2};
function bounds(){
 const xs=[],ys=[];
 for(let i=0;i<D.path.length;i+=3){xs.push(D.path[i+comp[A]]);ys.push(D.path[i+comp[B]]);}
 for(let i=0;i<D[A].length;i++){xs.push(D[A][i]);ys.push(D[B][i]);}
 if(D.pool&&A=='x'&&B=='y'){xs.push(D.pool[0],D.pool[2]);ys.push(D.pool[1],D.pool[3]);}
 x0=Math.min(...xs);x1=Math.max(...xs);y0=Math.min(...ys);y1=Math.max(...ys);
 sc=0.92*Math.min(view.width/(x1-x0||1),view.height/(y1-y0||1));cx=(x0+x1)/2;cy=(y0+y1)/2;
}
bounds();
const X=x=>view.width/2+(x-cx)*sc,Y=y=>view.height/2-(y-cy)*sc;
const col=i=>`hsl(${(i*137.5)%360},70%,42%)`;
let k=0,playing=false,tm=0,speed=1;
function touching(i,t){for(let c=0;c<D.contacts.length;c+=4){const a=D.contacts[c],b=D.contacts[c+1];
 if((a==i+1||b==i+1)&&t>=D.contacts[c+2]&&t<=D.contacts[c+3])return true;}return false;}
let worstFrame=0;
function draw(){
 const f0=performance.now();
 const t=D.t[k];cv.clearRect(0,0,view.width,view.height);
 const top=(A=='x'&&B=='y');
 if(D.pool&&top){cv.strokeStyle='#000';cv.lineWidth=3;cv.strokeRect(X(D.pool[0]),Y(D.pool[3]),(D.pool[2]-D.pool[0])*sc,(D.pool[3]-D.pool[1])*sc);}
 cv.strokeStyle='#4682b4';cv.lineWidth=1;
 for(let a=0;top&&a<D.arrows.length;a+=4){const px=D.arrows[a],py=D.arrows[a+1],vx=D.arrows[a+2],vy=D.arrows[a+3];
  const L=Math.hypot(vx,vy);if(L<1e-9)continue;const len=0.45*(D.pool[2]-D.pool[0])/9*Math.max(0.3,Math.min(1,L/0.2));
  const ux=vx/L,uy=vy/L,ex=px+ux*len,ey=py+uy*len,hd=0.3*len;
  cv.beginPath();cv.moveTo(X(px),Y(py));cv.lineTo(X(ex),Y(ey));
  cv.lineTo(X(ex-hd*(ux-0.5*uy)),Y(ey-hd*(uy+0.5*ux)));cv.moveTo(X(ex),Y(ey));cv.lineTo(X(ex-hd*(ux+0.5*uy)),Y(ey-hd*(uy-0.5*ux)));cv.stroke();}
 cv.strokeStyle='#999';cv.lineWidth=2;cv.beginPath();
 for(let i=0;i<D.path.length;i+=3){const f=i?'lineTo':'moveTo';cv[f](X(D.path[i+comp[A]]),Y(D.path[i+comp[B]]));}cv.stroke();
 for(let i=0;i<N;i++){
  const q=k*N+i,px=D[A][q],py=D[B][q],h=top?D.h[q]:0,hit=touching(i,t);
  cv.strokeStyle=col(i);cv.lineWidth=1;cv.beginPath();
  for(let s=Math.max(0,k-200);s<=k;s++){const f=s>Math.max(0,k-200)?'lineTo':'moveTo';cv[f](X(D[A][s*N+i]),Y(D[B][s*N+i]));}cv.stroke();
  cv.save();cv.translate(X(px),Y(py));cv.rotate(-h);
  cv.fillStyle=hit?'#e00':(D.alive[q]?col(i):'#777');cv.strokeStyle=hit?'#e00':'#000';
  if(D.hull.length&&top){cv.beginPath();for(let v=0;v<D.hull.length;v+=2){const f=v?'lineTo':'moveTo';cv[f](D.hull[v]*sc,-D.hull[v+1]*sc);}cv.closePath();cv.globalAlpha=0.8;cv.fill();cv.globalAlpha=1;cv.lineWidth=hit?3:1;cv.stroke();}
  else{cv.beginPath();cv.moveTo(9,0);cv.lineTo(-6,5);cv.lineTo(-6,-5);cv.closePath();cv.fill();}
  cv.restore();cv.fillStyle='#000';cv.font='12px sans-serif';cv.fillText(String(i+1),X(px)+8,Y(py)-8);
 }
 // gap strip: adjacent ω gaps with the r–R band
 cs.clearRect(0,0,strip.width,strip.height);
 const g0=0,g1=Math.max(D.R*1.5,0.1),GY=g=>strip.height-8-(g-g0)/(g1-g0)*(strip.height-24);
 cs.fillStyle='rgba(0,160,0,0.15)';cs.fillRect(0,GY(D.R),strip.width,GY(D.r)-GY(D.R));
 cs.fillStyle='#000';cs.font='11px sans-serif';cs.fillText('ω gaps, band r = '+D.r+' … R = '+D.R,6,12);
 const w=[];for(let i=0;i<N;i++){const q=k*N+i;if(D.alive[q])w.push(D.w[q]);}w.sort((a,b)=>a-b);
 for(let g=0;g+1<w.length;g++){const v=w[g+1]-w[g],bx=20+g*(strip.width-40)/Math.max(1,w.length-1);
  cs.fillStyle=(v>D.r&&v<D.R)?'#2a7':'#d22';cs.fillRect(bx,GY(Math.min(v,g1)),Math.max(3,(strip.width-40)/Math.max(1,w.length-1)-4),GY(0)-GY(Math.min(v,g1)));}
 document.getElementById('time').textContent='t = '+t.toFixed(2)+' s';slider.value=k;
 worstFrame=Math.max(worstFrame,performance.now()-f0);document.body.dataset.worstFrameMs=worstFrame.toFixed(2);
}
function setK(v){k=Math.max(0,Math.min(K-1,v));tm=D.t[k];draw();}
slider.oninput=()=>setK(+slider.value);
document.getElementById('speed').onchange=e=>{speed=+e.target.value;};
const btn=document.getElementById('play');
btn.onclick=()=>{playing=!playing;btn.textContent=playing?'pause':'play';if(playing&&k>=K-1)setK(0);};
setInterval(()=>{if(!playing)return;tm+=0.016*speed;let j=k;while(j<K-1&&D.t[j+1]<=tm)j++;
 if(j>=K-1){j=K-1;playing=false;btn.textContent='play';document.body.dataset.done='1';}k=j;draw();},16);
const plane=document.getElementById('plane');
if(D.dim!=3)document.getElementById('viewsel').style.display='none';
plane.onchange=()=>{A=plane.value[0];B=plane.value[1];bounds();draw();};
if(location.hash=='#play'){speed=64;document.getElementById('speed').value='64';playing=true;btn.textContent='pause';}
draw();
</script></body></html>
"##;
