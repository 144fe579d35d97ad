"""Fluid-structure coupling on the wetted surfaces (the paper's Eqs. (20), (26a), (28b)):
the node-to-node interface, the structure partners (shell, elastic piston) and the coupling
schemes ('staggered' = the paper's Figure 3, 'semi-implicit' = pressure and structure solved
together). See docs/theory.md."""
