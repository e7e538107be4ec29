# Experimental conditions of Figs. 4, 9, 10, 12: the drive's ~2 ms dead time (Fig. 4a) on the
# current command, injected by the orchestrator, and the 1 um encoder quantization.  The observer
# includes the known dead time in G_sc (gsc_delay, paper Sec. III: "their transfer functions
# should also be added in G_sc"); it matters only where the observer is active (w > 0 or identify).
fmus:
  plant:
    start: {quantize: true}
  observer:
    start: {gsc_delay: 2}
connections:
  plant.iq_ref: {from: observer.iq_ref, delay: 2 ms}
