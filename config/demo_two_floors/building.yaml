# Two floors of the demo building, one above the other, joined by a lift and a stair:
# foresight's own building format (docs/interfaces.md, "foresight's own buildings").
#   foresight regions config/demo_two_floors
#   foresight predict config/demo_two_floors --level G --pose 5.0,5.0,0.0
#   foresight render config/demo_two_floors --level G --pose 5.0,5.0,0.0 --out two_floors.png
levels:
  - {name: G, elevation: 0.0, dir: ../demo}
  - {name: F1, elevation: 3.5, dir: ../demo}
portals:
  - name: lift
    kind: lift
    stops: [{level: G, x: 5.0, y: 5.0}, {level: F1, x: 5.0, y: 5.0}]
  - name: stairs
    kind: stairs
    stops: [{level: G, x: 1.0, y: 5.0}, {level: F1, x: 1.0, y: 5.0}]
    m_per_level: 8.0
