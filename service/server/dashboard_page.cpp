// The built-in dashboard: one self-contained page drawing canvas charts from /api/dashboard;
// under them (the charts keep their place) the running recomputations (progress bars, ETA) from
// /api/recomputations, every 2 s, and the broomstick of the latest stream with a well from
// /api/well.
#include "server/http_server.hpp"

namespace annulus::server {

// Long by design: the page is one HTML/JS text constant, not code.
const std::string& dashboardHtml() {
  static const std::string page = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>annulus service</title>
<style>
 body{font-family:DejaVu Sans,Arial,sans-serif;margin:16px;background:#ffffff;color:#222}
 h1{font-size:20px;margin:0 0 8px 0}
 .tiles{display:flex;gap:12px;margin-bottom:12px}
 .tile{border:1px solid #ccc;border-radius:6px;padding:8px 12px;min-width:150px}
 .tile b{display:block;font-size:18px}
 .grid{display:grid;grid-template-columns:repeat(2,560px);gap:12px}
 .chart{border:1px solid #ccc;border-radius:6px;padding:6px}
 .chart h2{font-size:14px;margin:0 0 4px 0}
 .legend span{font-size:12px;margin-right:10px;color:#444}
 .recomp{margin:12px 0 0 0;border:1px solid #ccc;border-radius:6px;padding:6px 10px;width:1122px}
 .recomp h2{font-size:14px;margin:0 0 4px 0}
 .recomp table{border-collapse:collapse;width:100%;font-size:12px}
 .recomp td,.recomp th{text-align:left;padding:2px 6px}
 .bar{width:260px;height:12px;background:#eee;border-radius:3px;overflow:hidden}
 .bar div{height:12px;background:#2ca02c}
</style></head>
<body data-rendered="0">
<h1>annulus advisory service</h1>
<div class="tiles">
 <div class="tile">model<b id="model">none loaded</b></div>
 <div class="tile">requests (total)<b id="requests">0</b></div>
 <div class="tile">predictions (total)<b id="predictions">0</b></div>
 <div class="tile">out of envelope<b id="ooe">0 %</b></div>
 <div class="tile">recomputation queue<b id="recomp">0 queued / 0 running</b></div>
 <div class="tile">rig state (open streams)<b id="rigstate">no stream</b></div>
</div>
<div class="grid">
 <div class="chart"><h2>request rate (1/s)</h2><canvas id="c_rate" width="548" height="200"></canvas>
  <div class="legend"><span>blue: all RPCs</span><span>red: errors</span></div></div>
 <div class="chart"><h2>unary call latency (ms)</h2><canvas id="c_lat" width="548" height="200"></canvas>
  <div class="legend"><span>green: p50</span><span>orange: p99</span></div></div>
 <div class="chart"><h2>predictions by resonance risk (1/s)</h2><canvas id="c_risk" width="548" height="200"></canvas>
  <div class="legend"><span>teal: low</span><span>gold: moderate</span><span>magenta: high</span></div></div>
 <div class="chart"><h2>out-of-envelope predictions (1/s) and recomputation queue</h2><canvas id="c_ooe" width="548" height="200"></canvas>
  <div class="legend"><span>purple: out of envelope</span><span>brown: queued jobs</span></div></div>
 <div class="chart"><h2>live stream: measured vs predicted torque (N m)</h2><canvas id="c_tq" width="548" height="200"></canvas>
  <div class="legend"><span>black: measured (TQA)</span><span>blue: predicted friction torque</span><span>light blue: 95 % band</span></div></div>
 <div class="chart"><h2>live stream: friction coefficient and channel issues (1/s, scaled 1/100)</h2><canvas id="c_fr" width="548" height="200"></canvas>
  <div class="legend"><span>red: estimate</span><span>green: trend</span><span>grey: channel issues / 100</span></div></div>
</div>
<div class="recomp"><h2>running recomputations</h2>
 <table><thead><tr><th>name</th><th>progress</th><th></th><th>ETA</th><th>finishes (UTC)</th>
  <th>attempt</th><th>resumed at</th><th>executor</th></tr></thead>
 <tbody id="recomp_rows"><tr><td colspan="8">none running</td></tr></tbody></table>
 <div id="recomp_queued" style="font-size:12px;color:#444"></div></div>
<div id="wellbox" style="display:none;margin-top:12px">
<h1 id="wellname">broomstick</h1>
<div class="grid">
 <div class="chart"><h2>hookload (kN) vs bit depth (m), friction 0.1 .. 0.4</h2><canvas id="c_bh" width="548" height="360"></canvas>
  <div class="legend"><span>solid: pick-up</span><span>dashed: slack-off</span><span>grey: rotating</span><span>dots: measured (red pick-up, blue slack-off)</span></div></div>
 <div class="chart"><h2>rotating surface torque (kN m) vs bit depth (m), friction 0.1 .. 0.4</h2><canvas id="c_bt" width="548" height="360"></canvas>
  <div class="legend"><span>lines: off bottom, soft-string</span><span>dots: measured (black)</span></div></div>
</div></div>
<script>
const COLORS={req:'#1f77b4',err:'#d62728',p50:'#2ca02c',p99:'#ff7f0e',low:'#17becf',mod:'#bcbd22',high:'#e377c2',ooe:'#9467bd',queue:'#8c564b',meas:'#000000',pred:'#1f77b4',band:'#9ecae1',est:'#d62728',trend:'#2ca02c',iss:'#7f7f7f'};
function draw(id, t, lines){
  const c=document.getElementById(id), g=c.getContext('2d'), W=c.width, H=c.height, L=44, B=20;
  g.clearRect(0,0,W,H); g.fillStyle='#fff'; g.fillRect(0,0,W,H);
  let ymax=0; for(const l of lines) for(const v of l.v) ymax=Math.max(ymax,v);
  ymax = ymax>0 ? ymax*1.15 : 1;
  g.strokeStyle='#ddd'; g.fillStyle='#666'; g.font='11px sans-serif'; g.lineWidth=1;
  for(let i=0;i<=4;i++){const y=H-B-(H-B-6)*i/4; g.beginPath(); g.moveTo(L,y); g.lineTo(W-4,y); g.stroke();
    g.fillText((ymax*i/4).toPrecision(3),2,y+4);}
  if(t.length<2){g.fillText('waiting for data',W/2-40,H/2); return 0;}
  const t0=t[0], t1=t[t.length-1], span=Math.max(1,t1-t0);
  g.fillText('-'+Math.round(span)+' s',L,H-4); g.fillText('now',W-30,H-4);
  for(const l of lines){ g.strokeStyle=l.c; g.lineWidth=3; g.beginPath();
    for(let i=0;i<t.length;i++){const x=L+(W-4-L)*(t[i]-t0)/span, y=H-B-(H-B-6)*l.v[i]/ymax;
      if(i) g.lineTo(x,y); else g.moveTo(x,y);} g.stroke(); }
  return t.length;
}
function duration(s){
  if(s===null||s===undefined) return 'measuring';
  s=Math.round(s); if(s<60) return s+' s';
  if(s<3600) return Math.floor(s/60)+' min '+(s%60)+' s';
  return Math.floor(s/3600)+' h '+Math.round((s%3600)/60)+' min';
}
function cell(tr,text){const td=document.createElement('td'); td.textContent=text; tr.appendChild(td); return td;}
async function refreshRecomputations(){
  try{
    const r=await fetch('/api/recomputations',{cache:'no-store'}); const d=await r.json();
    const body=document.getElementById('recomp_rows'); body.textContent='';
    for(const j of d.running){
      const tr=document.createElement('tr'); cell(tr,j.name);
      const bar=document.createElement('div'); bar.className='bar'; const fill=document.createElement('div');
      fill.style.width=(100*Math.min(1,Math.max(0,j.progress))).toFixed(1)+'%'; bar.appendChild(fill);
      const td=document.createElement('td'); td.appendChild(bar); tr.appendChild(td);
      cell(tr,(100*j.progress).toFixed(1)+' %'); cell(tr,duration(j.eta_s));
      cell(tr,j.finish_time ? j.finish_time.replace('T',' ').replace('Z','') : '');
      cell(tr,String(j.attempts));
      cell(tr,j.resumed_from ? (100*j.resumed_from.fraction).toFixed(0)+' % (t = '+j.resumed_from.time_s+' s)' : '');
      cell(tr,j.executor+(j.slurm_job_id ? ' '+j.slurm_job_id : ''));
      body.appendChild(tr);
    }
    if(!d.running.length){const tr=document.createElement('tr'); const td=cell(tr,'none running'); td.colSpan=8; body.appendChild(tr);}
    document.getElementById('recomp_queued').textContent = d.queued_total ? d.queued_total+' queued' : '';
    document.body.setAttribute('data-recomputations', String(d.running.length));
  }catch(e){ document.getElementById('recomp_queued').textContent='recomputations unavailable'; }
}
async function refresh(){
  refreshRecomputations();
  try{
    const r=await fetch('/api/dashboard',{cache:'no-store'}); const d=await r.json(); const s=d.series;
    document.getElementById('model').textContent = d.model ? d.model+' '+d.version : 'none loaded';
    document.getElementById('requests').textContent = Math.round(d.totals.requests);
    document.getElementById('predictions').textContent = Math.round(d.totals.predictions);
    const ooe = d.totals.predictions>0 ? 100*d.totals.out_of_envelope/d.totals.predictions : 0;
    document.getElementById('ooe').textContent = ooe.toFixed(1)+' %';
    const q=s.recomputations_queued, ru=s.recomputations_running;
    document.getElementById('recomp').textContent=(q.length?q[q.length-1]:0)+' queued / '+(ru.length?ru[ru.length-1]:0)+' running';
    let n=draw('c_rate',s.t,[{v:s.requests_per_s,c:COLORS.req},{v:s.errors_per_s,c:COLORS.err}]);
    draw('c_lat',s.t,[{v:s.p50_ms,c:COLORS.p50},{v:s.p99_ms,c:COLORS.p99}]);
    draw('c_risk',s.t,[{v:s.low_per_s,c:COLORS.low},{v:s.moderate_per_s,c:COLORS.mod},{v:s.high_per_s,c:COLORS.high}]);
    draw('c_ooe',s.t,[{v:s.out_of_envelope_per_s,c:COLORS.ooe},{v:s.recomputations_queued,c:COLORS.queue}]);
    const pm=s.stream_predicted_torque_Nm, sd=s.stream_predicted_torque_sd_Nm;
    draw('c_tq',s.t,[{v:pm.map((m,i)=>m+1.96*sd[i]),c:COLORS.band},{v:pm.map((m,i)=>Math.max(0,m-1.96*sd[i])),c:COLORS.band},
                     {v:pm,c:COLORS.pred},{v:s.stream_measured_torque_Nm,c:COLORS.meas}]);
    draw('c_fr',s.t,[{v:s.friction_estimate,c:COLORS.est},{v:s.friction_trend,c:COLORS.trend},{v:s.channel_issues_per_s.map(x=>x/100),c:COLORS.iss}]);
    document.getElementById('rigstate').textContent = d.rig_states || 'no stream';
    document.body.setAttribute('data-rendered', String(n));
  }catch(e){ document.getElementById('model').textContent='metrics unavailable'; }
}
const FR_COLORS=['#2ca02c','#1f77b4','#ff7f0e','#d62728','#9467bd','#8c564b'];
// x: a figure (scaled), y: bit depth growing downward; lines {x[], c, dash}, points {x, y, c}.
function drawDepth(id, depth, lines, points){
  const c=document.getElementById(id), g=c.getContext('2d'), W=c.width, H=c.height, L=50, T=8, B=22;
  g.clearRect(0,0,W,H); g.fillStyle='#fff'; g.fillRect(0,0,W,H);
  let xmin=Infinity, xmax=-Infinity, dmax=0;
  for(const l of lines) for(const v of l.x) if(isFinite(v)){xmin=Math.min(xmin,v); xmax=Math.max(xmax,v);}
  for(const p of points){ if(isFinite(p.x)){xmin=Math.min(xmin,p.x); xmax=Math.max(xmax,p.x);} dmax=Math.max(dmax,p.y); }
  for(const d of depth) dmax=Math.max(dmax,d);
  if(!isFinite(xmin)){xmin=0; xmax=1;} if(xmax<=xmin) xmax=xmin+1; if(dmax<=0) dmax=1;
  const pad=0.05*(xmax-xmin); xmin-=pad; xmax+=pad;
  const X=v=>L+(W-4-L)*(v-xmin)/(xmax-xmin), Y=d=>T+(H-B-T)*d/dmax;
  g.strokeStyle='#ddd'; g.fillStyle='#666'; g.font='11px sans-serif'; g.lineWidth=1;
  for(let i=0;i<=4;i++){const y=T+(H-B-T)*i/4; g.beginPath(); g.moveTo(L,y); g.lineTo(W-4,y); g.stroke();
    g.fillText(Math.round(dmax*i/4),2,y+4);
    const x=L+(W-4-L)*i/4; g.fillText((xmin+(xmax-xmin)*i/4).toPrecision(3),x-12,H-6);}
  for(const l of lines){ g.strokeStyle=l.c; g.lineWidth=2; g.setLineDash(l.dash||[]); g.beginPath();
    let on=false; for(let i=0;i<depth.length;i++){ if(!isFinite(l.x[i])){on=false; continue;}
      if(on) g.lineTo(X(l.x[i]),Y(depth[i])); else {g.moveTo(X(l.x[i]),Y(depth[i])); on=true;} }
    g.stroke(); }
  g.setLineDash([]);
  for(const p of points){ g.fillStyle=p.c; g.beginPath(); g.arc(X(p.x),Y(p.y),3,0,2*Math.PI); g.fill(); }
  return points.length;
}
async function refreshWell(){
  try{
    const r=await fetch('/api/well',{cache:'no-store'}); const d=await r.json();
    const box=document.getElementById('wellbox');
    if(!d.well){ box.style.display='none'; return; }
    box.style.display='block';
    document.getElementById('wellname').textContent='broomstick: well '+d.well+(d.error?' ('+d.error+')':'');
    const k=v=>(v===null||v===undefined)?NaN:v/1000, hl=[], tl=[];
    d.frictions.forEach((f,i)=>{ const c=FR_COLORS[i%FR_COLORS.length];
      hl.push({x:d.pick_up_hookload_N[i].map(k),c:c}); hl.push({x:d.slack_off_hookload_N[i].map(k),c:c,dash:[6,4]});
      tl.push({x:d.rotating_torque_Nm[i].map(k),c:c}); });
    if(d.frictions.length) hl.push({x:d.rotating_hookload_N[0].map(k),c:'#999'});
    const hp=[], tp=[];
    for(const p of d.measured){
      if(p.operation==='pick_up') hp.push({x:k(p.value),y:p.bit_depth_m,c:'#d62728'});
      else if(p.operation==='slack_off') hp.push({x:k(p.value),y:p.bit_depth_m,c:'#1f77b4'});
      else tp.push({x:k(p.value),y:p.bit_depth_m,c:'#000'}); }
    const n=drawDepth('c_bh',d.bit_depth_m,hl,hp)+drawDepth('c_bt',d.bit_depth_m,tl,tp);
    box.setAttribute('data-points', String(n));
  }catch(e){}
}
refresh(); setInterval(refresh, 2000);
refreshWell(); setInterval(refreshWell, 2000);
</script></body></html>
)HTML";
  return page;
}

}  // namespace annulus::server
