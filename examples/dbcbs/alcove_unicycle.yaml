environment:
  min: [0, 0]
  max: [4, 1.5]
  obstacles:
    - type: box
      center: [0.75, 0.25]
      size: [1.5, 0.5]
    - type: box
      center: [3.25, 0.25]
      size: [1.5, 0.5]
    - type: box
      center: [2.0, 1.25]
      size: [4.0, 0.5]
   
robots:
  - type: unicycle_first_order_0
    start: [0.5,0.75,0] # x,y,theta
    goal: [3.5,0.75,0] # x,y,theta
  - type: unicycle_first_order_0
    start: [1.5,0.75,0] # x,y,theta
    goal: [2.5,0.75,0] # x,y,theta