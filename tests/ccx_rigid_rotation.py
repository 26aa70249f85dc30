"""Does CalculiX's perturbation stiffness carry the follower-pressure load stiffness?

Usage: ccx_rigid_rotation.py JOB_mat   (a MATRIXSTORAGE job of `rolltyre fe torus` whose
perturbation step starts with `*BOUNDARY, OP=NEW`, so that K covers every DOF)

A rigid rotation of an equilibrium under a follower pressure is an equilibrium, so the full
tangent stiffness applied to the infinitesimal rotation field Ω × x of the *deformed* state
(.inp nodes + the last static DISP block of the .frd) vanishes at every node off the rim
(where only the rotated rim reactions remain). Without the load stiffness it equals the rotated
pressure nodal forces there instead. Prints |K r| for a translation (must vanish: a check of
the reading) and two rotations, and per section radius of the nodes (the pressurised inner
face is at the smallest radius). Diagnostic for the README; not run by the test suite.
"""
import sys

import numpy as np

job=sys.argv[1]
inp=open(job+'.inp').read().split('\n')
nodes={}
i=inp.index('*NODE, NSET=NTYRE')+1
while not inp[i].startswith('*'):
    a=inp[i].split(','); nodes[int(a[0])]=np.array([float(x) for x in a[1:4]]); i+=1
rim=set()
j=[k for k,l in enumerate(inp) if l.startswith('*NSET, NSET=RIM')][0]+1
while not inp[j].startswith('*'):
    rim.update(int(x) for x in inp[j].split(',') if x.strip()); j+=1
# last DISP block
frd=open(job+'.frd').read().split('\n')
starts=[k for k,l in enumerate(frd) if l.startswith(' -4  DISP')]
u={}
if starts:
    k=starts[-1]+5
    while frd[k].startswith(' -1'):
        l=frd[k]; n=int(l[3:13]); u[n]=np.array([float(l[13:25]),float(l[25:37]),float(l[37:49])]); k+=1
dof=[tuple(int(x) for x in l.split('.')) for l in open(job+'.dof').read().split()]
idx={d:q for q,d in enumerate(dof)}
n=len(dof)
rows=[];cols=[];vals=[]
for l in open(job+'.sti'):
    a=l.split()
    if len(a)<3: continue
    rows.append(int(a[0])-1); cols.append(int(a[1])-1); vals.append(float(a[2]))
rows=np.array(rows);cols=np.array(cols);vals=np.array(vals)
def K(x):
    y=np.zeros(n); np.add.at(y,rows,vals*x[cols]); off=rows!=cols; np.add.at(y,cols[off],vals[off]*x[rows[off]]); return y
def field(f):
    x=np.zeros(n)
    for (nd,d),q in idx.items():
        p=nodes[nd]+u.get(nd,0)
        x[q]=f(p)[d-1]
    return x
isrim=np.array([nd in rim for (nd,d) in dof])
for name,f in [('translation x',lambda p:np.array([1.0,0,0])),('rotation about x (tilt)',lambda p:np.cross([1.0,0,0],p)),('rotation about z (axle)',lambda p:np.cross([0,0,1.0],p))]:
    r=field(f); y=K(r)
    print(f"{job}: {name}: |K r| off the rim {np.linalg.norm(y[~isrim]):.3e}, on the rim {np.linalg.norm(y[isrim]):.3e}, max entry off rim {np.abs(y[~isrim]).max():.3e} N (|K|·|r| scale {np.abs(vals).max()*np.linalg.norm(r)/np.sqrt(n):.3e})")
r=field(lambda p:np.cross([1.0,0,0],p)); y=K(r)
per={}
for (nd,d),q in idx.items():
    per.setdefault(nd,0.0); per[nd]+=y[q]**2
rs={}
for nd,v in per.items():
    X=nodes[nd]; rho=np.hypot(np.hypot(X[0],X[1])-0.2, X[2])  # the default torus: section centre at 0.2 m
    key=round(rho,4); rs.setdefault(key,[]).append((np.sqrt(v), nd in rim))
for key in sorted(rs):
    a=[v for v,isr in rs[key] if not isr]
    print(f"section radius {key:.4f} m: {len(a)} free nodes, max |K r| {max(a) if a else 0:.3e} N, rms {np.sqrt(np.mean(np.square(a))) if a else 0:.3e}")
