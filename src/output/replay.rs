//! A self-contained `replay.html` of a run directory: one HTML file with the recorded
//! data inline and a small canvas player (no network, no external script or font).
//! It shows the pool and the path, each hull with its id and heading, current arrows,
//! contacts in red, a time slider, play/pause and speed, and a strip of the adjacent ω
//! gaps against the r–R band. `replay.html#play` starts playing at once at 64×.
//!
//! 3D worlds open in a perspective view (drag to orbit, wheel or pinch to zoom; the
//! planar views stay in the view menu): the path, trails, the basin box with its floor
//! currents for tank runs, each tank vehicle as its hull box at the recorded roll,
//! pitch and yaw (drawn enlarged by a chosen factor), single integrators as dots. 3D
//! replays keep every k-th sample, at most [`MAX_3D_SAMPLES`] robot-samples in all;
//! 2D replays keep every sample.
//!
//! It reads a complete run directory only ([`RunData::load`]); it does not simulate.
//! Writing into a `String` (`write!`) cannot fail, so its result is ignored here.

use crate::error::Result;
use crate::number::{self, Style};
use crate::output::rundir::RunData;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn arr(o: &mut String, v: impl Iterator<Item = f64>) {
    o.push('[');
    for (k, x) in v.enumerate() {
        if k > 0 {
            o.push(',');
        }
        number::write(o, x, Style::Json4);
    }
    o.push(']');
}

/// 3D replays embed at most this many robot-samples (frames × robots): later frames
/// are taken every k-th sample so that the file stays a few MB.
pub const MAX_3D_SAMPLES: usize = 50_000;

/// The sample indices a replay shows: every one in 2D; in 3D every k-th, k the
/// smallest that keeps [`MAX_3D_SAMPLES`], and always the last.
pub fn frames(samples: usize, robots: usize, dim: usize) -> Vec<usize> {
    let k = if dim == 3 {
        (samples * robots).div_ceil(MAX_3D_SAMPLES).max(1)
    } else {
        1
    };
    let mut v: Vec<usize> = (0..samples).step_by(k).collect();
    if samples > 0 && v.last() != Some(&(samples - 1)) {
        v.push(samples - 1);
    }
    v
}

/// Write `dir/replay.html` (the directory's manifest checked first, and updated);
/// returns its path.
pub fn write(dir: &Path) -> Result<PathBuf> {
    let d = RunData::load(dir)?;
    let w = &d.world;
    let n = d.robots;
    let ks = frames(d.times.len(), n, d.dim);
    let mut j = String::with_capacity(64 * ks.len() * n);
    // a string always encodes as JSON; the fallback is never taken
    let title = serde_json::to_string(&d.title()).unwrap_or_else(|_| "\"\"".into());
    // writing into a String cannot fail
    let _ = write!(j, "{{\"title\":{title},\"n\":{n},\"dim\":{},\"r\":", d.dim);
    number::write(&mut j, w.safety_radius, Style::Json4);
    j.push_str(",\"R\":");
    number::write(&mut j, w.sensing_radius, Style::Json4);
    j.push(',');
    j.push_str("\"t\":");
    arr(&mut j, ks.iter().map(|&k| d.times[k]));
    let axes: &[(&str, usize)] = if d.dim == 3 {
        &[("x", 0), ("y", 1), ("z", 2)]
    } else {
        &[("x", 0), ("y", 1)]
    };
    let per = |v: &Vec<Vec<f64>>| -> Vec<f64> { ks.iter().flat_map(|&k| v[k].iter().copied()).collect() };
    for &(name, f) in axes {
        // writing into a String cannot fail
        let _ = write!(j, ",\"{name}\":");
        arr(&mut j, ks.iter().flat_map(|&k| d.pos[k].iter().map(move |p| p[f])));
    }
    j.push_str(",\"h\":");
    arr(&mut j, per(&d.heading).into_iter());
    j.push_str(",\"w\":");
    arr(&mut j, per(&d.omega).into_iter());
    j.push_str(",\"alive\":");
    arr(
        &mut j,
        ks.iter()
            .flat_map(|&k| d.alive[k].iter().map(|&a| if a { 1.0 } else { 0.0 })),
    );
    let period = w.path.period().unwrap_or(crate::path::OPEN_SPAN);
    j.push_str(",\"path\":");
    arr(
        &mut j,
        (0..=600).flat_map(|k| {
            let p = w.path.eval(period * k as f64 / 600.0).f;
            [p[0], p[1], p[2]]
        }),
    );
    plant_json(&mut j, w);
    j.push_str(",\"contacts\":");
    let t_last = d.times[d.times.len() - 1];
    arr(
        &mut j,
        d.contacts
            .iter()
            .flat_map(|c| [c.a as f64, c.b as f64, c.start, c.end.unwrap_or(t_last)]),
    );
    if d.dim == 3 {
        scene_json(&mut j, &d, &ks);
    }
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

/// Current arrows (x, y, vx, vy) on a 9 × 9 grid over the floor plan.
fn current_arrows(center: [f64; 2], size: [f64; 2], currents: &[crate::vessel::current::Current]) -> Vec<f64> {
    let (x0, y0) = (center[0] - 0.5 * size[0], center[1] - 0.5 * size[1]);
    let mut a = Vec::new();
    for i in 0..9 {
        for k in 0..9 {
            let q = [
                x0 + size[0] * (i as f64 + 0.5) / 9.0,
                y0 + size[1] * (k as f64 + 0.5) / 9.0,
            ];
            let mut v = [0.0; 2];
            for c in currents {
                let (cv, _) = c.sample(q, 0.0, [0.0; 2]);
                v[0] += cv[0];
                v[1] += cv[1];
            }
            a.extend([q[0], q[1], v[0], v[1]]);
        }
    }
    a
}

/// The pool's walls, the hull outline and the current arrows (empty off the pool; a
/// tank's currents go with the 3D scene).
fn plant_json(j: &mut String, w: &crate::World) {
    let (pool, outline, arrows) = match &w.plant {
        crate::world::Plant::Pool(p) => {
            let (x0, y0) = (p.center[0] - 0.5 * p.size[0], p.center[1] - 0.5 * p.size[1]);
            (
                Some([x0, y0, x0 + p.size[0], y0 + p.size[1]]),
                p.vessel.outline.clone(),
                current_arrows(p.center, p.size, &p.currents),
            )
        }
        crate::world::Plant::Tank(_) | crate::world::Plant::SingleIntegrator => (None, vec![], vec![]),
    };
    j.push_str(",\"pool\":");
    match pool {
        Some(b) => arr(j, b.into_iter()),
        None => j.push_str("null"),
    }
    j.push_str(",\"hull\":");
    arr(j, outline.iter().flat_map(|q| [q[0], q[1]]));
    j.push_str(",\"arrows\":");
    arr(j, arrows.into_iter());
}

/// What the 3D view adds: the frames' stride, the basin box (x₀, y₀, z₀, x₁, y₁, z₁),
/// the hull box (length, width, height), the current arrows on the floor, and each
/// vehicle's roll, pitch, yaw per frame (tank runs; empty otherwise).
fn scene_json(j: &mut String, d: &RunData, ks: &[usize]) {
    // writing into a String cannot fail
    let _ = write!(j, ",\"samples\":{},\"stride\":", d.times.len());
    number::write(j, if ks.len() > 1 { ks[1] as f64 } else { 1.0 }, Style::Json4);
    let (basin, hull, arrows) = match &d.world.plant {
        crate::world::Plant::Tank(t) => {
            let lo = [0, 1, 2].map(|k| t.center[k] - 0.5 * t.size[k]);
            let hi = [0, 1, 2].map(|k| t.center[k] + 0.5 * t.size[k]);
            let arrows = current_arrows([t.center[0], t.center[1]], [t.size[0], t.size[1]], &t.currents);
            (Some([lo, hi].concat()), t.vehicle.file.hull.to_vec(), arrows)
        }
        _ => (None, vec![], vec![]),
    };
    j.push_str(",\"basin\":");
    match basin {
        Some(b) => arr(j, b.into_iter()),
        None => j.push_str("null"),
    }
    j.push_str(",\"box\":");
    arr(j, hull.into_iter());
    j.push_str(",\"floor_arrows\":");
    arr(j, arrows.into_iter());
    for (name, a) in [("roll", 0), ("pitch", 1), ("yaw", 2)] {
        // writing into a String cannot fail
        let _ = write!(j, ",\"{name}\":");
        if d.vehicles.is_empty() {
            j.push_str("[]");
        } else {
            arr(
                j,
                ks.iter()
                    .flat_map(|&k| d.vehicles[k].iter().map(move |v| v.attitude[a])),
            );
        }
    }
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
<script>window.onerror=(m,src,line)=>{document.body.dataset.error=String(m)+' (line '+line+')';};</script>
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
 if(is3)draw3(t);else{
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
// 3D perspective view (3D worlds): drag to orbit, wheel or pinch to zoom, double-click
// to reset; tank vehicles as their hull boxes at the recorded attitude, others as dots
let is3=false,az=-2.3,el=0.55,zoom=1,hs=1,faces=0;
const C3=[0,0,0],lo3=[Infinity,Infinity,Infinity],hi3=[-Infinity,-Infinity,-Infinity];
let R3=1;
function grow(x,y,z){const p=[x,y,z];for(let a=0;a<3;a++){if(!isFinite(p[a]))continue;lo3[a]=Math.min(lo3[a],p[a]);hi3[a]=Math.max(hi3[a],p[a]);}}
if(D.dim==3){
 for(let i=0;i<D.path.length;i+=3)grow(D.path[i],D.path[i+1],D.path[i+2]);
 for(let i=0;i<D.x.length;i++)grow(D.x[i],D.y[i],D.z[i]);
 if(D.basin){grow(D.basin[0],D.basin[1],D.basin[2]);grow(D.basin[3],D.basin[4],D.basin[5]);}
 for(let a=0;a<3;a++){if(!(lo3[a]<=hi3[a])){lo3[a]=-1;hi3[a]=1;}C3[a]=(lo3[a]+hi3[a])/2;}
 R3=Math.max(1e-6,0.5*Math.hypot(hi3[0]-lo3[0],hi3[1]-lo3[1],hi3[2]-lo3[2]));
 if(D.box&&D.box.length==3){hs=16;for(const s of [1,2,4,8,16])if(D.box[0]*s>=0.06*R3){hs=s;break;}}
}
function camera(){
 const ca=Math.cos(az),sa=Math.sin(az),ce=Math.cos(el),se=Math.sin(el),dist=3*R3/zoom,b=[ce*ca,ce*sa,se];
 return {b:b,r:[-sa,ca,0],u:[-se*ca,-se*sa,ce],e:[C3[0]+dist*b[0],C3[1]+dist*b[1],C3[2]+dist*b[2]],
  f:0.5*view.height/Math.tan(0.35),near:1e-3*R3};
}
// screen x, y and depth of a world point; null behind the camera
function proj(c,x,y,z){
 const dx=x-c.e[0],dy=y-c.e[1],dz=z-c.e[2],zc=-(dx*c.b[0]+dy*c.b[1]+dz*c.b[2]);
 if(!(zc>c.near))return null;
 return [view.width/2+c.f*(dx*c.r[0]+dy*c.r[1])/zc,view.height/2-c.f*(dx*c.u[0]+dy*c.u[1]+dz*c.u[2])/zc,zc];
}
// a polyline of m points given by p(j) = [x, y, z]; broken where a point is behind
function poly3(c,m,p){
 cv.beginPath();let pen=false;
 for(let j=0;j<m;j++){const w=p(j),q=proj(c,w[0],w[1],w[2]);
  if(!q){pen=false;continue;}if(pen)cv.lineTo(q[0],q[1]);else cv.moveTo(q[0],q[1]);pen=true;}
 cv.stroke();
}
function niceStep(span){const s=span/10,e=Math.pow(10,Math.floor(Math.log10(s))),m=s/e;return e*(m<1.5?1:m<3.5?2:m<7.5?5:10);}
function grid3(c,x0,x1,y0,y1,z){
 const st=niceStep(Math.max(x1-x0,y1-y0));cv.strokeStyle='#e4e4e4';cv.lineWidth=1;
 for(let x=Math.ceil(x0/st)*st;x<=x1+1e-9;x+=st)poly3(c,2,j=>[x,j?y1:y0,z]);
 for(let y=Math.ceil(y0/st)*st;y<=y1+1e-9;y+=st)poly3(c,2,j=>[j?x1:x0,y,z]);
}
function basin3(c,b){
 const X=[b[0],b[3]],Y=[b[1],b[4]],Z=[b[2],b[5]],fl=[[0,0],[1,0],[1,1],[0,1]].map(v=>proj(c,X[v[0]],Y[v[1]],Z[0]));
 if(fl.every(q=>q)){cv.fillStyle='rgba(70,110,160,0.07)';cv.beginPath();fl.forEach((q,m)=>m?cv.lineTo(q[0],q[1]):cv.moveTo(q[0],q[1]));cv.closePath();cv.fill();}
 grid3(c,X[0],X[1],Y[0],Y[1],Z[0]);
 for(let l=0;l<2;l++){
  cv.strokeStyle=l?'#4682b4':'#555';cv.lineWidth=l?1:2;cv.setLineDash(l?[6,4]:[]);
  poly3(c,5,j=>[X[(j==1||j==2)?1:0],Y[(j==2||j==3)?1:0],Z[l]]);
 }
 cv.setLineDash([]);cv.strokeStyle='#999';cv.lineWidth=1;
 for(let m=0;m<4;m++)poly3(c,2,j=>[X[(m==1||m==2)?1:0],Y[(m==2||m==3)?1:0],Z[j]]);
 // currents, on the floor
 cv.strokeStyle='#4682b4';
 for(let a=0;a<D.floor_arrows.length;a+=4){const px=D.floor_arrows[a],py=D.floor_arrows[a+1],vx=D.floor_arrows[a+2],vy=D.floor_arrows[a+3];
  const L=Math.hypot(vx,vy);if(L<1e-9)continue;const len=0.45*(X[1]-X[0])/9*Math.max(0.3,Math.min(1,L/0.2));
  const ux=vx/L,uy=vy/L,ex=px+ux*len,ey=py+uy*len,hd=0.3*len;
  poly3(c,3,j=>j==0?[px,py,Z[0]]:j==1?[ex,ey,Z[0]]:[ex-hd*(ux-0.5*uy),ey-hd*(uy+0.5*ux),Z[0]]);
  poly3(c,2,j=>j?[ex-hd*(ux+0.5*uy),ey-hd*(uy-0.5*ux),Z[0]]:[ex,ey,Z[0]]);}
}
// body to world, R = Rz(yaw) Ry(pitch) Rx(roll)
function rot(r,p,y){const cr=Math.cos(r),sr=Math.sin(r),cp=Math.cos(p),sp=Math.sin(p),cy=Math.cos(y),sy=Math.sin(y);
 return [[cy*cp,cy*sp*sr-sy*cr,cy*sp*cr+sy*sr],[sy*cp,sy*sp*sr+cy*cr,sy*sp*cr-cy*sr],[-sp,cp*sr,cp*cr]];}
// faces: corner indices (bit 0: +x, bit 1: +y, bit 2: +z), the body axis of the normal and its sign
const FACES=[[0,2,6,4,0,-1],[1,5,7,3,0,1],[0,4,5,1,1,-1],[2,3,7,6,1,1],[0,1,3,2,2,-1],[4,6,7,5,2,1]];
const LIGHT=[0.3,0.45,0.84];
function hullFaces(c,i,q,hit,out){
 const R=rot(D.roll[q],D.pitch[q],D.yaw[q]),p=[D.x[q],D.y[q],D.z[q]],h=[0.5*hs*D.box[0],0.5*hs*D.box[1],0.5*hs*D.box[2]];
 const W=[],S=[];
 for(let m=0;m<8;m++){const b=[(m&1?1:-1)*h[0],(m&2?1:-1)*h[1],(m&4?1:-1)*h[2]];
  const w=[0,1,2].map(a=>p[a]+R[a][0]*b[0]+R[a][1]*b[1]+R[a][2]*b[2]);W.push(w);S.push(proj(c,w[0],w[1],w[2]));}
 if(S.some(s=>!s))return;
 for(const f of FACES){
  const n=[R[0][f[4]]*f[5],R[1][f[4]]*f[5],R[2][f[4]]*f[5]],fc=[0,1,2].map(a=>(W[f[0]][a]+W[f[2]][a])/2);
  if(n[0]*(c.e[0]-fc[0])+n[1]*(c.e[1]-fc[1])+n[2]*(c.e[2]-fc[2])<=0)continue;
  const sh=0.4+0.6*Math.max(0,n[0]*LIGHT[0]+n[1]*LIGHT[1]+n[2]*LIGHT[2]),nose=f[4]==0&&f[5]>0;
  const L=Math.round((nose?18:28)+(nose?14:34)*sh),alive=D.alive[q];
  out.push({d:(S[f[0]][2]+S[f[1]][2]+S[f[2]][2]+S[f[3]][2])/4,s:[S[f[0]],S[f[1]],S[f[2]],S[f[3]]],
   fill:hit?`hsl(0,85%,${L+10}%)`:alive?`hsl(${(i*137.5)%360},70%,${L}%)`:`hsl(0,0%,${L+10}%)`,edge:hit?'#e00':'#222'});
 }
}
function triad(c){
 const o=[46,view.height-46],names=['x','y','z'],cols=['#c33','#3a3','#33c'];
 cv.font='12px sans-serif';cv.lineWidth=2;
 for(let a=0;a<3;a++){const ex=o[0]+28*c.r[a],ey=o[1]-28*c.u[a];
  cv.strokeStyle=cols[a];cv.beginPath();cv.moveTo(o[0],o[1]);cv.lineTo(ex,ey);cv.stroke();
  cv.fillStyle=cols[a];cv.fillText(names[a],ex+3,ey+4);}
}
function draw3(t){
 const c=camera(),floor=D.basin?D.basin[2]:lo3[2];
 if(D.basin)basin3(c,D.basin);else grid3(c,lo3[0],hi3[0],lo3[1],hi3[1],floor);
 cv.strokeStyle='#999';cv.lineWidth=2;poly3(c,D.path.length/3,j=>[D.path[3*j],D.path[3*j+1],D.path[3*j+2]]);
 const s0=Math.max(0,k-200),fs=[],dots=[];
 for(let i=0;i<N;i++){
  const q=k*N+i,hit=touching(i,t);
  cv.strokeStyle=col(i);cv.lineWidth=1;poly3(c,k-s0+1,j=>{const u=(s0+j)*N+i;return [D.x[u],D.y[u],D.z[u]];});
  cv.strokeStyle='rgba(0,0,0,0.18)';cv.setLineDash([3,3]);poly3(c,2,j=>[D.x[q],D.y[q],j?floor:D.z[q]]);cv.setLineDash([]);
  if(D.box.length==3&&D.roll.length)hullFaces(c,i,q,hit,fs);
  const p=proj(c,D.x[q],D.y[q],D.z[q]);if(p)dots.push([p,i,q,hit]);
 }
 fs.sort((a,b)=>b.d-a.d);faces=fs.length;
 for(const f of fs){cv.fillStyle=f.fill;cv.strokeStyle=f.edge;cv.lineWidth=1;cv.beginPath();
  f.s.forEach((s,m)=>m?cv.lineTo(s[0],s[1]):cv.moveTo(s[0],s[1]));cv.closePath();cv.fill();cv.stroke();}
 cv.font='12px sans-serif';
 for(const [p,i,q,hit] of dots.sort((a,b)=>b[0][2]-a[0][2])){
  if(!(D.box.length==3&&D.roll.length)){cv.fillStyle=hit?'#e00':(D.alive[q]?col(i):'#777');cv.strokeStyle='#000';cv.lineWidth=1;
   cv.beginPath();cv.arc(p[0],p[1],5,0,2*Math.PI);cv.fill();cv.stroke();}
  cv.fillStyle='#000';cv.fillText(String(i+1),p[0]+8,p[1]-8);
 }
 triad(c);
 cv.fillStyle='#666';cv.font='11px sans-serif';
 cv.fillText('3D perspective: drag to orbit, wheel or pinch to zoom, double-click to reset'+(D.box.length==3&&D.roll.length?` · hulls drawn ×${hs}`:'')+(D.stride>1?` · every ${D.stride}th sample`:''),8,14);
}
const ptrs=new Map();
view.addEventListener('pointerdown',e=>{if(!is3)return;try{view.setPointerCapture(e.pointerId);}catch(_){}ptrs.set(e.pointerId,[e.clientX,e.clientY]);});
view.addEventListener('pointermove',e=>{
 if(!is3||!ptrs.has(e.pointerId))return;const old=ptrs.get(e.pointerId),now=[e.clientX,e.clientY];
 if(ptrs.size==1){az-=0.01*(now[0]-old[0]);el=Math.max(-1.55,Math.min(1.55,el+0.01*(now[1]-old[1])));}
 else{for(const [id,o] of ptrs)if(id!=e.pointerId){const d0=Math.hypot(old[0]-o[0],old[1]-o[1]),d1=Math.hypot(now[0]-o[0],now[1]-o[1]);
  if(d0>1)zoom=Math.max(0.2,Math.min(60,zoom*d1/d0));break;}}
 ptrs.set(e.pointerId,now);e.preventDefault();draw();});
for(const ev of ['pointerup','pointercancel'])view.addEventListener(ev,e=>{ptrs.delete(e.pointerId);});
view.addEventListener('wheel',e=>{if(!is3)return;e.preventDefault();zoom=Math.max(0.2,Math.min(60,zoom*Math.exp(-0.0015*e.deltaY)));draw();},{passive:false});
view.addEventListener('dblclick',()=>{if(!is3)return;az=-2.3;el=0.55;zoom=1;draw();});
// what the tests read: painted pixels of the view and hull faces of the last frame
function probe(){const im=cv.getImageData(0,0,view.width,view.height).data;let m=0;
 for(let q=0;q<im.length;q+=4)if(im[q+3]>0&&(im[q]<235||im[q+1]<235||im[q+2]<235))m++;
 document.body.dataset.paintedPixels=m;document.body.dataset.faces=faces;}
const plane=document.getElementById('plane');
if(D.dim!=3)document.getElementById('viewsel').style.display='none';
plane.onchange=()=>{is3=plane.value=='3d';if(!is3){A=plane.value[0];B=plane.value[1];bounds();}view.style.touchAction=is3?'none':'';draw();};
if(D.dim==3){
 plane.insertBefore(new Option('3D perspective','3d',true,true),plane.firstChild);plane.value='3d';is3=true;view.style.touchAction='none';
 if(D.box.length==3&&D.roll.length){
  const l=document.createElement('label'),sel=document.createElement('select');l.textContent='hulls × ';sel.id='hullscale';
  for(const v of [1,2,4,8,16])sel.add(new Option(String(v),String(v),v==hs,v==hs));
  sel.onchange=()=>{hs=+sel.value;draw();};l.appendChild(sel);document.getElementById('viewsel').after(l);
 }
}
if(location.hash=='#play'){speed=64;document.getElementById('speed').value='64';playing=true;btn.textContent='pause';}
draw();
if(is3)probe();
// #gestures: a scripted drag, wheel turn and pinch, for the tests
if(is3&&location.hash=='#gestures'){
 const pe=(type,id,x,y)=>view.dispatchEvent(new PointerEvent(type,{pointerId:id,clientX:x,clientY:y,bubbles:true,cancelable:true}));
 const a0=az,e0=el;pe('pointerdown',1,300,300);pe('pointermove',1,360,280);pe('pointerup',1,360,280);
 const z0=zoom;view.dispatchEvent(new WheelEvent('wheel',{deltaY:-200,bubbles:true,cancelable:true}));
 const z1=zoom;pe('pointerdown',1,300,300);pe('pointerdown',2,400,300);pe('pointermove',2,500,300);pe('pointerup',2,500,300);pe('pointerup',1,300,300);
 document.body.dataset.gestures=[az-a0,el-e0,z1/z0,zoom/z1].map(v=>v.toFixed(4)).join(',');
 probe();
}
document.body.dataset.ready='1';
</script></body></html>
"##;
