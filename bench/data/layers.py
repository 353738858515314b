#!/usr/bin/env python3
"""Writes layers.svg (see SOURCE.md): python3 layers.py layers.svg"""
import random, sys
random.seed(1)
W = 2048
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{W}">',
       '<defs><linearGradient id="l" x1="0" x2="1"><stop offset="0" stop-color="red" stop-opacity="0.3"/><stop offset="1" stop-color="blue"/></linearGradient></defs>',
       f'<rect width="{W}" height="{W}" fill="#eee"/>']
def c(): return random.uniform(40, W-40), random.uniform(40, W-40), random.uniform(10, 60)
for k in range(20):
    x, y, r = c()
    out.append(f'<g opacity="0.6"><circle cx="{x:.2f}" cy="{y:.2f}" r="{r:.2f}" fill="green"/><rect x="{x:.2f}" y="{y:.2f}" width="{r:.2f}" height="{r:.2f}" fill="navy"/></g>')
    x, y, r = c()
    out.append(f'<circle cx="{x:.2f}" cy="{y:.2f}" r="{r:.2f}" fill="url(#l)"/>')
    x, y, r = c()
    out.append(f'<circle cx="{x:.2f}" cy="{y:.2f}" r="{r:.2f}" fill="orange" fill-opacity="0.5"/>')
out.append('</svg>')
open(sys.argv[1], 'w').write('\n'.join(out))
