objects:
  - id: office_1_desk_1
    class: table
    x: 1.000
    y: 0.488
    yaw: 0.000
    size: {width: 1.263, depth: 0.675}
    z_range: [0.000, 0.750]
  - id: office_1_desk_1_chair
    class: chair
    x: 0.918
    y: 0.965
    yaw: -1.684
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: office_1_desk_1_laptop
    class: laptop
    x: 1.059
    y: 0.454
    yaw: -3.057
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: office_1_desk_1_cup
    class: cup
    x: 0.518
    y: 0.330
    yaw: -0.522
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: office_1_desk_2
    class: table
    x: 0.490
    y: 3.200
    yaw: -1.571
    size: {width: 1.596, depth: 0.680}
    z_range: [0.000, 0.750]
  - id: office_1_desk_2_chair
    class: chair
    x: 0.970
    y: 3.154
    yaw: 3.131
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: office_1_desk_2_laptop
    class: laptop
    x: 0.456
    y: 3.003
    yaw: 1.615
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: office_1_desk_2_cup
    class: cup
    x: 0.330
    y: 3.848
    yaw: 1.404
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: office_1_desk_2_bottle
    class: bottle
    x: 0.300
    y: 2.522
    yaw: -1.571
    size: {width: 0.070, depth: 0.070}
    z_range: [0.750, 1.000]
  - id: office_2_desk_1
    class: table
    x: 4.300
    y: 0.491
    yaw: 0.000
    size: {width: 1.329, depth: 0.683}
    z_range: [0.000, 0.750]
  - id: office_2_desk_1_chair
    class: chair
    x: 4.275
    y: 0.973
    yaw: -1.411
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: office_2_desk_1_laptop
    class: laptop
    x: 4.009
    y: 0.457
    yaw: -0.254
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: office_2_desk_1_cup
    class: cup
    x: 4.815
    y: 0.330
    yaw: -1.391
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: office_2_desk_2
    class: table
    x: 6.564
    y: 1.600
    yaw: 1.571
    size: {width: 1.231, depth: 0.672}
    z_range: [0.000, 0.750]
  - id: office_2_desk_2_chair
    class: chair
    x: 6.088
    y: 1.791
    yaw: 0.102
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: office_2_desk_2_laptop
    class: laptop
    x: 6.598
    y: 1.471
    yaw: 1.615
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: office_2_desk_2_cup
    class: cup
    x: 6.720
    y: 2.066
    yaw: 0.560
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: office_2_cupboard_1
    class: cupboard
    x: 3.825
    y: 2.800
    yaw: -1.571
    size: {width: 0.891, depth: 0.450}
    z_range: [0.000, 1.100]
  - id: kitchen_counter_1
    class: cupboard
    x: 8.555
    y: 0.450
    yaw: 0.000
    size: {width: 1.631, depth: 0.600}
    z_range: [0.000, 0.900]
  - id: kitchen_counter_1_refrigerator
    class: refrigerator
    x: 9.710
    y: 0.500
    yaw: 0.000
    size: {width: 0.700, depth: 0.700}
    z_range: [0.000, 1.800]
  - id: kitchen_counter_1_microwave
    class: microwave
    x: 8.372
    y: 0.400
    yaw: 0.000
    size: {width: 0.500, depth: 0.360}
    z_range: [0.900, 1.200]
  - id: kitchen_counter_1_cup_1
    class: cup
    x: 9.120
    y: 0.450
    yaw: -0.457
    size: {width: 0.080, depth: 0.080}
    z_range: [0.900, 1.000]
  - id: kitchen_table_1
    class: table
    x: 8.300
    y: 2.830
    yaw: 3.142
    size: {width: 1.285, depth: 0.839}
    z_range: [0.000, 0.750]
  - id: kitchen_table_1_chair_1
    class: chair
    x: 8.621
    y: 2.271
    yaw: 1.558
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: kitchen_table_1_chair_2
    class: chair
    x: 7.979
    y: 2.271
    yaw: 1.347
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: kitchen_table_1_chair_3
    class: chair
    x: 8.621
    y: 3.390
    yaw: -1.543
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: kitchen_table_1_chair_4
    class: chair
    x: 7.979
    y: 3.390
    yaw: -1.407
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: kitchen_table_1_cup_1
    class: cup
    x: 8.575
    y: 2.597
    yaw: -1.753
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: kitchen_table_1_cup_2
    class: cup
    x: 8.025
    y: 3.017
    yaw: 0.754
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: kitchen_table_1_bottle_1
    class: bottle
    x: 8.300
    y: 2.737
    yaw: 3.142
    size: {width: 0.070, depth: 0.070}
    z_range: [0.750, 1.000]
  - id: corridor_cupboard_1
    class: cupboard
    x: 1.750
    y: 5.625
    yaw: 3.142
    size: {width: 0.930, depth: 0.450}
    z_range: [0.000, 1.100]
  - id: meeting_room_table_1
    class: table
    x: 1.401
    y: 8.433
    yaw: 3.142
    size: {width: 2.501, depth: 1.035}
    z_range: [0.000, 0.750]
  - id: meeting_room_table_1_chair_1
    class: chair
    x: 2.235
    y: 7.775
    yaw: 1.807
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_chair_2
    class: chair
    x: 2.235
    y: 9.090
    yaw: -1.452
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_chair_3
    class: chair
    x: 1.401
    y: 7.775
    yaw: 1.623
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_chair_4
    class: chair
    x: 1.401
    y: 9.090
    yaw: -1.673
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_chair_5
    class: chair
    x: 0.567
    y: 7.775
    yaw: 1.357
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_chair_6
    class: chair
    x: 0.567
    y: 9.090
    yaw: -1.691
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: meeting_room_table_1_laptop_1
    class: laptop
    x: 2.235
    y: 8.183
    yaw: -2.871
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: meeting_room_table_1_laptop_2
    class: laptop
    x: 0.567
    y: 8.683
    yaw: -2.918
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: meeting_room_table_1_laptop_3
    class: laptop
    x: 1.401
    y: 8.183
    yaw: 3.094
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: meeting_room_table_1_cup_1
    class: cup
    x: 1.985
    y: 8.683
    yaw: 1.270
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: meeting_room_table_1_cup_2
    class: cup
    x: 0.317
    y: 8.183
    yaw: 1.331
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: meeting_room_table_1_bottle_1
    class: bottle
    x: 2.485
    y: 8.308
    yaw: 3.142
    size: {width: 0.070, depth: 0.070}
    z_range: [0.750, 1.000]
  - id: meeting_room_cupboard_1
    class: cupboard
    x: 4.175
    y: 7.571
    yaw: 1.571
    size: {width: 0.854, depth: 0.450}
    z_range: [0.000, 1.100]
  - id: restroom_toilet_1
    class: toilet
    x: 5.786
    y: 9.520
    yaw: 3.142
    size: {width: 0.400, depth: 0.650}
    z_range: [0.000, 0.450]
  - id: restroom_toilet_1_handbasin
    class: handbasin
    x: 5.014
    y: 9.675
    yaw: 3.142
    size: {width: 0.450, depth: 0.350}
    z_range: [0.700, 0.900]
  - id: bathroom_bathtub_1
    class: bathtub
    x: 7.583
    y: 9.475
    yaw: 3.142
    size: {width: 1.673, depth: 0.750}
    z_range: [0.000, 0.600]
  - id: bathroom_toilet_1
    class: toilet
    x: 8.270
    y: 8.009
    yaw: 1.571
    size: {width: 0.400, depth: 0.650}
    z_range: [0.000, 0.450]
  - id: bathroom_toilet_1_washbasin
    class: washbasin
    x: 8.375
    y: 7.191
    yaw: 1.571
    size: {width: 0.600, depth: 0.450}
    z_range: [0.700, 0.900]
  - id: study_desk_1
    class: table
    x: 9.600
    y: 9.501
    yaw: 3.142
    size: {width: 1.538, depth: 0.699}
    z_range: [0.000, 0.750]
  - id: study_desk_1_chair
    class: chair
    x: 9.408
    y: 9.011
    yaw: 1.382
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: study_desk_1_laptop
    class: laptop
    x: 9.392
    y: 9.536
    yaw: -0.064
    size: {width: 0.340, depth: 0.240}
    z_range: [0.750, 0.770]
  - id: study_desk_1_cup
    class: cup
    x: 10.219
    y: 9.670
    yaw: -0.291
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: bedroom_bed_1
    class: bed
    x: 12.000
    y: 8.850
    yaw: 3.142
    size: {width: 1.764, depth: 2.000}
    z_range: [0.000, 0.550]
  - id: bedroom_bed_1_nightstand_1
    class: cupboard
    x: 13.097
    y: 9.650
    yaw: 3.142
    size: {width: 0.450, depth: 0.400}
    z_range: [0.000, 0.550]
  - id: bedroom_bed_1_cup
    class: cup
    x: 13.097
    y: 9.650
    yaw: 2.737
    size: {width: 0.080, depth: 0.080}
    z_range: [0.550, 0.650]
  - id: bedroom_bed_1_nightstand_2
    class: cupboard
    x: 10.903
    y: 9.650
    yaw: 3.142
    size: {width: 0.450, depth: 0.400}
    z_range: [0.000, 0.550]
  - id: bedroom_bed_1_bottle
    class: bottle
    x: 10.903
    y: 9.600
    yaw: 3.142
    size: {width: 0.070, depth: 0.070}
    z_range: [0.550, 0.800]
  - id: bedroom_wardrobe_1
    class: wardrobe
    x: 14.550
    y: 7.800
    yaw: 1.571
    size: {width: 1.527, depth: 0.600}
    z_range: [0.000, 2.000]
  - id: living_room_sofa_1
    class: sofa
    x: 14.400
    y: 2.700
    yaw: 1.571
    size: {width: 1.878, depth: 0.900}
    z_range: [0.000, 0.850]
  - id: living_room_sofa_1_table
    class: table
    x: 13.225
    y: 2.700
    yaw: 1.571
    size: {width: 1.026, depth: 0.550}
    z_range: [0.000, 0.450]
  - id: living_room_sofa_1_cup
    class: cup
    x: 13.225
    y: 2.950
    yaw: 2.199
    size: {width: 0.080, depth: 0.080}
    z_range: [0.450, 0.550]
  - id: living_room_sofa_1_bottle
    class: bottle
    x: 13.125
    y: 2.400
    yaw: 1.571
    size: {width: 0.070, depth: 0.070}
    z_range: [0.450, 0.700]
  - id: living_room_table_1
    class: table
    x: 11.750
    y: 0.555
    yaw: 0.000
    size: {width: 1.249, depth: 0.810}
    z_range: [0.000, 0.750]
  - id: living_room_table_1_chair_1
    class: chair
    x: 11.438
    y: 1.100
    yaw: -1.747
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: living_room_table_1_chair_2
    class: chair
    x: 12.062
    y: 1.100
    yaw: -1.721
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: living_room_table_1_chair_3
    class: chair
    x: 10.986
    y: 0.555
    yaw: 0.218
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: living_room_table_1_chair_4
    class: chair
    x: 12.514
    y: 0.555
    yaw: 2.967
    size: {width: 0.480, depth: 0.480}
    z_range: [0.000, 0.900]
  - id: living_room_table_1_cup_1
    class: cup
    x: 11.482
    y: 0.780
    yaw: 2.572
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: living_room_table_1_cup_2
    class: cup
    x: 12.018
    y: 0.375
    yaw: 1.073
    size: {width: 0.080, depth: 0.080}
    z_range: [0.750, 0.850]
  - id: living_room_table_1_bottle_1
    class: bottle
    x: 11.750
    y: 0.645
    yaw: 0.000
    size: {width: 0.070, depth: 0.070}
    z_range: [0.750, 1.000]
  - id: living_room_cupboard_1
    class: cupboard
    x: 12.200
    y: 5.625
    yaw: 3.142
    size: {width: 0.944, depth: 0.450}
    z_range: [0.000, 1.100]
