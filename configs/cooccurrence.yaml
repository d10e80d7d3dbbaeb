# Object–room common-sense table for the `cooccurrence` backend of `batchnav serve-llm`.
#
# Written by hand from everyday household knowledge (not derived from any house generator table or
# dataset). Each object lists the rooms it is typically found in, with a typicality in [0, 1]:
# 1 = almost every room of this kind has one, 0.5 = about half do, 0.1 = it happens. Unlisted rooms
# count as 0. The backend scores an object cluster for a goal g as
#   score(C, g) = sum_r P(r | C) * w_g(r),  P(r | C) = mean over the cluster's known objects of
#   w_o(r) / sum_r' w_o(r'),
# i.e. the expected typicality of the goal in the rooms the cluster's objects suggest; a cluster that
# contains the goal itself scores 1. Names are matched after lower-casing, '_'/'-' -> ' ', the
# aliases below, a plural 's'/'es' strip, and finally the last word ("kitchen cabinet" -> cabinet).
# A room word inside a name ("bathroom cabinet") pulls the object into that room.
rooms: [kitchen, living_room, dining_room, bedroom, bathroom, office, hallway, laundry_room, garage, gym, outdoor]

# Words that name a room inside object names, and the room they mean.
room_words:
  kitchen: kitchen
  living room: living_room
  lounge: living_room
  dining: dining_room
  bedroom: bedroom
  bathroom: bathroom
  toilet room: bathroom
  restroom: bathroom
  office: office
  study: office
  hallway: hallway
  corridor: hallway
  laundry: laundry_room
  garage: garage
  gym: gym
  patio: outdoor
  garden: outdoor
  balcony: outdoor

aliases:
  tv_monitor: tv
  tv monitor: tv
  television: tv
  television set: tv
  potted plant: plant
  houseplant: plant
  house plant: plant
  flower pot: plant
  flowerpot: plant
  plant pot: plant
  couch: sofa
  loveseat: sofa
  sectional: sofa
  settee: sofa
  chest of drawers: dresser
  chest: dresser
  commode: dresser
  fridge: refrigerator
  freezer: refrigerator
  cooker: stove
  range: stove
  stovetop: stove
  hob: stove
  cooktop: stove
  toilet seat: toilet
  wc: toilet
  bath: bathtub
  tub: bathtub
  shower stall: shower
  shower head: shower
  washer: washing machine
  washbasin: sink
  basin: sink
  kitchen sink: sink
  bathroom sink: sink
  night stand: nightstand
  bedside table: nightstand
  bedside cabinet: nightstand
  end table: side table
  bookcase: bookshelf
  book shelf: bookshelf
  closet: wardrobe
  armoire: wardrobe
  pillow: cushion
  throw pillow: cushion
  computer monitor: monitor
  screen: monitor
  laptop: computer
  pc: computer
  office chair: desk chair
  recliner: armchair
  ottoman: footstool
  pouf: footstool
  bar stool: stool
  barstool: stool
  treadmill: gym equipment
  exercise bike: gym equipment
  exercise machine: gym equipment
  weights: gym equipment
  dumbbell: gym equipment
  yoga mat: gym equipment
  clothing: clothes
  shirt: clothes
  jacket: clothes
  coat: clothes
  photo: picture
  painting: picture
  poster: picture
  frame: picture
  picture frame: picture
  artwork: picture
  blinds: curtain
  drapes: curtain
  carpet: rug
  mat: rug
  light: lamp
  floor lamp: lamp
  table lamp: lamp
  chandelier: ceiling light
  doorway: door
  entrance: door
  staircase: stairs
  step: stairs
  bin: trash can
  garbage can: trash can
  wastebasket: trash can
  cupboard: cabinet
  kitchen counter: counter
  countertop: counter
  worktop: counter
  vanity: bathroom vanity
  bath towel: towel
  hand towel: towel

objects:
  # --- the ObjectNav goal categories (HM3D 6, MP3D 21)
  chair:            {dining_room: 1.0, office: 0.8, kitchen: 0.6, living_room: 0.6, bedroom: 0.4, outdoor: 0.3}
  bed:              {bedroom: 1.0, living_room: 0.03, office: 0.05}
  plant:            {living_room: 0.6, outdoor: 0.6, dining_room: 0.4, hallway: 0.4, office: 0.4, kitchen: 0.3, bedroom: 0.3, bathroom: 0.2}
  toilet:           {bathroom: 1.0}
  tv:               {living_room: 0.9, bedroom: 0.45, gym: 0.3, office: 0.15, kitchen: 0.1}
  sofa:             {living_room: 1.0, office: 0.15, bedroom: 0.15, hallway: 0.05}
  table:            {dining_room: 1.0, kitchen: 0.6, living_room: 0.6, office: 0.4, outdoor: 0.5, bedroom: 0.2}
  picture:          {living_room: 0.8, hallway: 0.7, bedroom: 0.6, dining_room: 0.6, office: 0.5, bathroom: 0.2, kitchen: 0.2}
  cabinet:          {kitchen: 1.0, bathroom: 0.6, living_room: 0.4, office: 0.4, laundry_room: 0.5, garage: 0.4, dining_room: 0.3, bedroom: 0.3, hallway: 0.2}
  cushion:          {living_room: 1.0, bedroom: 0.6, office: 0.1, dining_room: 0.1}
  dresser:          {bedroom: 0.9, hallway: 0.1, living_room: 0.05}
  sink:             {kitchen: 1.0, bathroom: 1.0, laundry_room: 0.6, garage: 0.1}
  stool:            {kitchen: 0.6, bathroom: 0.15, garage: 0.3, living_room: 0.1, dining_room: 0.1}
  towel:            {bathroom: 1.0, kitchen: 0.4, gym: 0.3, laundry_room: 0.3}
  shower:           {bathroom: 0.9}
  bathtub:          {bathroom: 0.6}
  counter:          {kitchen: 1.0, bathroom: 0.6, laundry_room: 0.3}
  fireplace:        {living_room: 0.35, bedroom: 0.05, dining_room: 0.05}
  gym equipment:    {gym: 1.0, garage: 0.15, bedroom: 0.03, living_room: 0.03}
  seating:          {living_room: 0.9, dining_room: 0.7, office: 0.5, kitchen: 0.4, bedroom: 0.3, outdoor: 0.4, hallway: 0.2}
  clothes:          {bedroom: 0.9, laundry_room: 0.8, bathroom: 0.2, hallway: 0.2}
  # --- kitchen
  refrigerator:     {kitchen: 1.0, garage: 0.1}
  stove:            {kitchen: 1.0}
  oven:             {kitchen: 0.95}
  microwave:        {kitchen: 0.9, office: 0.03}
  dishwasher:       {kitchen: 0.6}
  kettle:           {kitchen: 0.7}
  toaster:          {kitchen: 0.5}
  coffee machine:   {kitchen: 0.5, office: 0.05}
  kitchen cabinet:  {kitchen: 1.0}
  kitchen island:   {kitchen: 0.4}
  range hood:       {kitchen: 0.8}
  cutting board:    {kitchen: 0.7}
  knife:            {kitchen: 1.0, dining_room: 0.3}
  pot:              {kitchen: 0.9}
  pan:              {kitchen: 0.9}
  plate:            {kitchen: 0.9, dining_room: 0.6}
  bowl:             {kitchen: 0.9, dining_room: 0.5}
  cup:              {kitchen: 0.9, dining_room: 0.4, office: 0.3, living_room: 0.2}
  bottle:           {kitchen: 0.7, dining_room: 0.3, bathroom: 0.3, garage: 0.2}
  fruit:            {kitchen: 0.6, dining_room: 0.3}
  # --- living room
  coffee table:     {living_room: 0.9}
  side table:       {living_room: 0.6, bedroom: 0.3, hallway: 0.1}
  armchair:         {living_room: 0.7, bedroom: 0.2, office: 0.2}
  footstool:        {living_room: 0.4, bedroom: 0.1}
  tv stand:         {living_room: 0.8, bedroom: 0.3}
  speaker:          {living_room: 0.6, office: 0.3, bedroom: 0.2, gym: 0.3}
  remote:           {living_room: 0.8, bedroom: 0.3}
  fireplace screen: {living_room: 0.2}
  piano:            {living_room: 0.15}
  bookshelf:        {living_room: 0.5, office: 0.8, bedroom: 0.3, hallway: 0.1}
  book:             {living_room: 0.6, office: 0.8, bedroom: 0.6}
  vase:             {living_room: 0.5, dining_room: 0.5, hallway: 0.3, bedroom: 0.2}
  rug:              {living_room: 0.8, bedroom: 0.6, hallway: 0.5, dining_room: 0.4, office: 0.3, bathroom: 0.4, kitchen: 0.2}
  curtain:          {living_room: 0.8, bedroom: 0.8, dining_room: 0.5, office: 0.4, bathroom: 0.3, kitchen: 0.3}
  lamp:             {living_room: 0.8, bedroom: 0.8, office: 0.6, hallway: 0.3}
  ceiling light:    {dining_room: 0.6, living_room: 0.5, hallway: 0.5, kitchen: 0.5, bedroom: 0.4, bathroom: 0.4, office: 0.4}
  clock:            {living_room: 0.5, kitchen: 0.4, office: 0.3, bedroom: 0.3, hallway: 0.2}
  # --- dining room
  dining table:     {dining_room: 1.0, kitchen: 0.4}
  sideboard:        {dining_room: 0.5, living_room: 0.3}
  china cabinet:    {dining_room: 0.4}
  candle:           {dining_room: 0.4, living_room: 0.3, bathroom: 0.2, bedroom: 0.2}
  tablecloth:       {dining_room: 0.4, kitchen: 0.1}
  # --- bedroom
  nightstand:       {bedroom: 0.9}
  wardrobe:         {bedroom: 0.8, hallway: 0.2}
  headboard:        {bedroom: 0.7}
  blanket:          {bedroom: 0.9, living_room: 0.4}
  mattress:         {bedroom: 0.9}
  crib:             {bedroom: 0.15}
  vanity table:     {bedroom: 0.25}
  alarm clock:      {bedroom: 0.5}
  toy:              {bedroom: 0.3, living_room: 0.2}
  hanger:           {bedroom: 0.5, laundry_room: 0.3}
  # --- bathroom
  bathroom vanity:  {bathroom: 0.8}
  mirror:           {bathroom: 1.0, bedroom: 0.6, hallway: 0.3, living_room: 0.2}
  toilet paper:     {bathroom: 1.0}
  soap:             {bathroom: 0.9, kitchen: 0.6, laundry_room: 0.2}
  toothbrush:       {bathroom: 0.9}
  shower curtain:   {bathroom: 0.5}
  bath mat:         {bathroom: 0.8}
  hair dryer:       {bathroom: 0.5, bedroom: 0.2}
  scale:            {bathroom: 0.4, bedroom: 0.1}
  # --- office
  desk:             {office: 1.0, bedroom: 0.4, living_room: 0.1}
  desk chair:       {office: 1.0, bedroom: 0.3}
  computer:         {office: 1.0, bedroom: 0.3, living_room: 0.1}
  monitor:          {office: 0.9, bedroom: 0.2}
  keyboard:         {office: 0.9, bedroom: 0.2}
  printer:          {office: 0.6}
  filing cabinet:   {office: 0.5}
  whiteboard:       {office: 0.3}
  paper:            {office: 0.8, living_room: 0.2, kitchen: 0.1}
  # --- hallway / entry
  door:             {hallway: 1.0, bedroom: 0.9, bathroom: 0.9, office: 0.8, kitchen: 0.5, living_room: 0.6, laundry_room: 0.7, garage: 0.8, dining_room: 0.4, gym: 0.5}
  window:           {living_room: 0.9, bedroom: 0.9, kitchen: 0.8, dining_room: 0.8, office: 0.8, bathroom: 0.5, hallway: 0.3, gym: 0.5, garage: 0.3}
  stairs:           {hallway: 0.7, living_room: 0.1}
  shoe rack:        {hallway: 0.6, garage: 0.1}
  shoe:             {hallway: 0.6, bedroom: 0.4}
  coat rack:        {hallway: 0.6}
  umbrella:         {hallway: 0.4}
  bench:            {hallway: 0.3, outdoor: 0.4, dining_room: 0.2, gym: 0.3}
  radiator:         {living_room: 0.4, bedroom: 0.4, bathroom: 0.4, hallway: 0.4, office: 0.3, kitchen: 0.3, dining_room: 0.3}
  # --- laundry / utility
  washing machine:  {laundry_room: 1.0, bathroom: 0.2, kitchen: 0.15, garage: 0.1}
  dryer:            {laundry_room: 0.8, garage: 0.1}
  ironing board:    {laundry_room: 0.5, bedroom: 0.1}
  laundry basket:   {laundry_room: 0.8, bedroom: 0.3, bathroom: 0.3}
  water heater:     {laundry_room: 0.4, garage: 0.4}
  broom:            {laundry_room: 0.5, kitchen: 0.2, garage: 0.2}
  vacuum cleaner:   {laundry_room: 0.3, hallway: 0.2, garage: 0.1}
  trash can:        {kitchen: 0.9, bathroom: 0.6, office: 0.6, bedroom: 0.2, garage: 0.4}
  # --- garage / outdoor
  car:              {garage: 0.9}
  bicycle:          {garage: 0.6, hallway: 0.1, outdoor: 0.3}
  tool:             {garage: 0.9, laundry_room: 0.1}
  toolbox:          {garage: 0.7}
  shelf:            {garage: 0.6, kitchen: 0.5, office: 0.5, living_room: 0.5, bathroom: 0.4, bedroom: 0.4, laundry_room: 0.5}
  box:              {garage: 0.7, office: 0.2, bedroom: 0.1}
  ladder:           {garage: 0.5}
  lawn mower:       {garage: 0.5, outdoor: 0.2}
  grill:            {outdoor: 0.5, garage: 0.1}
  patio chair:      {outdoor: 0.7}
  # --- gym
  exercise ball:    {gym: 0.5}
  weight bench:     {gym: 0.6, garage: 0.05}
  punching bag:     {gym: 0.3, garage: 0.05}
