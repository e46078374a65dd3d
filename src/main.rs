fn main() {
    println!("signmotion (being written)");
}
