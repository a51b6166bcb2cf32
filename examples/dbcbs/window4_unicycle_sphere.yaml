environment:
  min: [0.0, 0.0]
  max: [5, 5]
  obstacles:
    - type: box
      center: [2.5, 4.1]
      size: [0.2, 2.0]
    - type: box
      center: [2.5, 1.1]
      size: [0.2, 2.0]
robots:
  - type: unicycle_first_order_0_sphere
    start: [1,2,0] 
    goal: [4,3,0] 
  - type: unicycle_first_order_0_sphere
    start: [1,3,0] 
    goal: [4,2,0] 
  - type: unicycle_first_order_0_sphere
    start: [4,4,3.14] 
    goal: [1,4,3.14] 
  - type: unicycle_first_order_0_sphere
    start: [3,2.5,3.14] 
    goal: [1,2.5,3.14] 
  