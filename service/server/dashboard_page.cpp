// The built-in dashboard: one self-contained page drawing canvas charts from /api/dashboard.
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
async function refresh(){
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
refresh(); setInterval(refresh, 2000);
</script></body></html>
)HTML";
  return page;
}

}  // namespace annulus::server
