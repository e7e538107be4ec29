# expect: {scenarios}/base-closed-loop.yaml: master.order: no FMU named 'observer'; did you mean 'obsrver'?; must list every FMU once; missing obsrver
# expect: {scenarios}/base-closed-loop.yaml: connections.observer.iq_c: no FMU named 'observer' (in 'observer.iq_c'; 10 more uses of 'observer'); did you mean 'obsrver'?
include: ../../../scenarios/base-closed-loop.yaml
fmus: {observer: null, obsrver: {fmu: observer, step: 1 ms}}
