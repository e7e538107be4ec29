# The plant's current equals the (limited) command at once: what a continuous-time simulation of the
# paper's block diagram (I_q = I_q*, Sec. II) amounts to, in place of the 30 kHz PI current loop.
fmus:
  plant:
    start: {ideal_current_loop: true}
