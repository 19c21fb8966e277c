#!/usr/bin/env python3
"""The scaling table and plots of docs/RESULTS.md ("With the CCH potential") from the logs that
launch_scripts/scaling.sh writes: one routing-bench log per network (NAME.log in DIR).

    python3 launch_scripts/scaling_plot.py DIR

Writes DIR/table.md (the Markdown table) and DIR/scaling_cch.svg, DIR/scaling_cch_prep.svg
(log-log: fifo TD-A* p50/p99 against network size with the CCH and with the landmarks it
replaced, and the per-snapshot preparation). Plain SVG, no plotting library needed.
"""
import glob
import math
import re
import sys

if len(sys.argv) != 2:
    sys.exit("usage: scaling_plot.py DIR (the folder of launch_scripts/scaling.sh's logs)")
R = sys.argv[1]
rows = []
for f in sorted(glob.glob(R + '/*.log')):
    s=open(f).read()
    m=re.search(r'network (\S+) \((\d+) nodes, (\d+) arcs\)', s)
    if not m:
        sys.exit(f'{f}: no "network NAME (N nodes, M arcs)" line: not a routing-bench log (did the bench fail?)')
    name, nodes, arcs = m.group(1), int(m.group(2)), int(m.group(3))
    def row(label):
        for line in s.splitlines():
            if line.startswith('| '+label+' |'):
                c=[x.strip() for x in line.split('|')[1:-1]]
                return float(c[1]), float(c[2]), float(c[4])
        return None
    cch=row('fifo TD-A*'); base=row('fifo TD-A*, baseline: CorePotential::Landmarks (before the CCH)')
    dij=row('fifo TD-Dijkstra')
    pc=re.search(r'PreparedSnapshot::from_valid p50 ([\d.]+) ms', s.split('network ')[1]) if 'network ' in s else None
    pb=re.search(r'baseline CorePotential::Landmarks: RoutingNetwork::new [\d.]+ ms, PreparedSnapshot::from_valid p50 ([\d.]+) ms', s)
    cs=re.search(r'CCH of the core, (\d+) nodes, (\d+) supergraph edges, elimination tree depth (\d+)', s)
    ld=re.search(r'load ([\d.]+) ([\d.]+) ([\d.]+)', s)
    missing = [k for k, v in dict(cch=cch, base=base, dij=dij, prep=pc, base_prep=pb, cch_size=cs, load=ld).items() if v is None]
    if missing:
        sys.exit(f'{f}: incomplete routing-bench log, missing {missing} (expected a TDROUTE_BENCH_QUICK=1 run on a network with a CCH)')
    rows.append(dict(name=name,nodes=nodes,arcs=arcs,cch=cch,base=base,dij=dij,prep=float(pc.group(1)),bprep=float(pb.group(1)),core=int(cs.group(1)),edges=int(cs.group(2)),depth=int(cs.group(3)),load=ld.group(1)))
rows.sort(key=lambda r:r['nodes'])
old={'OL':252,'TG':821,'cal':232,'USA-road-d.DE':655,'USA-road-d.VT':731,'USA-road-d.ME':3406}
table=[]
table.append('| network | nodes | core (CCH edges, depth) | fifo TD-A* CCH p50 / p99 us (pops) | before: landmarks p50 / p99 us (pops) | TD-Dijkstra p50 us | preparation CCH / before ms | section 6 fifo p50 (eval) | load |')
table.append('|---|---:|---:|---:|---:|---:|---:|---:|---:|')
for r in rows:
    o=old.get(r['name'],'-')
    table.append(f"| {r['name']} | {r['nodes']:,} | {r['core']:,} ({r['edges']:,}, {r['depth']}) | {r['cch'][0]:,.0f} / {r['cch'][1]:,.0f} ({r['cch'][2]:,.0f}) | {r['base'][0]:,.0f} / {r['base'][1]:,.0f} ({r['base'][2]:,.0f}) | {r['dij'][0]:,.0f} | {r['prep']:.2f} / {r['bprep']:.2f} | {o} | {r['load']} |")

# SVG, log-log
W,H=720,460; L,Rm,T,B=80,190,40,60
def svg(path, title, ylabel, series):
    xs=[r['nodes'] for r in rows]
    ys=[y for _,_,pts,_ in series for (_,y) in pts if y and y>0]
    x0,x1=10**math.floor(math.log10(min(xs))),10**math.ceil(math.log10(max(xs)))
    y0,y1=10**math.floor(math.log10(min(ys))),10**math.ceil(math.log10(max(ys)))
    X=lambda x: L+(math.log10(x)-math.log10(x0))/(math.log10(x1)-math.log10(x0))*(W-L-Rm)
    Y=lambda y: H-B-(math.log10(y)-math.log10(y0))/(math.log10(y1)-math.log10(y0))*(H-T-B)
    o=[f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<text x="{W/2}" y="22" text-anchor="middle" font-size="14">{title}</text>']
    e=int(math.log10(x0))
    while 10**e<=x1:
        x=X(10**e); o.append(f'<line x1="{x:.1f}" y1="{T}" x2="{x:.1f}" y2="{H-B}" stroke="#ddd"/><text x="{x:.1f}" y="{H-B+16}" text-anchor="middle">1e{e}</text>'); e+=1
    e=int(math.log10(y0))
    while 10**e<=y1:
        y=Y(10**e); o.append(f'<line x1="{L}" y1="{y:.1f}" x2="{W-Rm}" y2="{y:.1f}" stroke="#ddd"/><text x="{L-6}" y="{y+4:.1f}" text-anchor="end">{10**e:g}</text>'); e+=1
    o.append(f'<rect x="{L}" y="{T}" width="{W-L-Rm}" height="{H-T-B}" fill="none" stroke="black"/>')
    o.append(f'<text x="{(L+W-Rm)/2}" y="{H-18}" text-anchor="middle">network nodes</text>')
    o.append(f'<text transform="translate(20,{(T+H-B)/2}) rotate(-90)" text-anchor="middle">{ylabel}</text>')
    for i,(label,color,pts,dash) in enumerate(series):
        pts=[(x,y) for x,y in pts if y and y>0]
        if len(pts)>1:
            d=' '.join(f'{X(x):.1f},{Y(y):.1f}' for x,y in pts)
            da='stroke-dasharray="5,4"' if dash else ''
            o.append(f'<polyline points="{d}" fill="none" stroke="{color}" stroke-width="1.5" {da}/>')
        for x,y in pts: o.append(f'<circle cx="{X(x):.1f}" cy="{Y(y):.1f}" r="3.5" fill="{color}"/>')
        if i == 0:
            for r,(x,y) in zip(rows,pts):
                short=r['name'].replace('USA-road-d.','').replace('-latest','')
                o.append(f'<text x="{X(x)+5:.1f}" y="{Y(y)+14:.1f}" font-size="10" fill="#333">{short}</text>')
        ly=T+14+i*18
        da='stroke-dasharray="5,4"' if dash else ''
        o.append(f'<line x1="{W-Rm+12}" y1="{ly-4}" x2="{W-Rm+32}" y2="{ly-4}" stroke="{color}" stroke-width="2" {da}/><text x="{W-Rm+36}" y="{ly}">{label}</text>')
    o.append('</svg>')
    open(path,'w').write('\n'.join(o)+'\n')
P=lambda k,i: [(r['nodes'], r[k][i]) for r in rows]
svg(R+'/scaling_cch.svg','fifo TD-A* per query, routing bench (1,000 random pairs)','latency (us), log',[
 ('CCH p50','#1f77b4',P('cch',0),False),('CCH p99','#1f77b4',P('cch',1),True),
 ('landmarks p50 (before)','#d62728',P('base',0),False),('landmarks p99 (before)','#d62728',P('base',1),True),
 ('section 6 eval p50 (old)','#7f7f7f',[(r['nodes'],old.get(r['name'])) for r in rows],True)])
svg(R+'/scaling_cch_prep.svg','per-snapshot preparation (serial, median of 11)','preparation (ms), log',[
 ('CCH','#1f77b4',[(r['nodes'],r['prep']) for r in rows],False),('landmarks (before)','#d62728',[(r['nodes'],r['bprep']) for r in rows],False)])
open(R + '/table.md', 'w').write('\n'.join(table) + '\n')
print('\n'.join(table))
